// The preview's VS Code side: one WebviewPanel per followed document, restored across reloads by a
// serializer, wired to the language client (fdd/scene, fdd/frames) and to the text editor.
import * as crypto from "crypto";
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";
import { PreviewController } from "./controller";
import type { LspRange, PreviewState, ToWebview } from "./protocol";

export const VIEW_TYPE = "fdd.preview";

interface Entry { panel: vscode.WebviewPanel; controller: PreviewController; uri: string; time: number }

export class PreviewManager implements vscode.WebviewPanelSerializer, vscode.Disposable {
  private readonly entries = new Set<Entry>();
  private readonly subs: vscode.Disposable[] = [];

  constructor(
    private readonly context: vscode.ExtensionContext,
    private readonly client: () => LanguageClient | undefined,
    private readonly log: vscode.OutputChannel,
    private readonly settings: () => { debounceMs: number; maxFrames: number },
    private readonly onTime: (time: number | null) => void,
    /** The shared time (views/time.ts) and the editor mode's gestures (editor/preview.ts). */
    private readonly shared?: { setTime(uri: string, time: number): void;
      editObject(uri: string, raw: unknown, scene: PreviewController["scene"]): void },
  ) {
    this.subs.push(
      vscode.workspace.onDidChangeTextDocument((e) => {
        for (const x of this.entries) if (x.uri === e.document.uri.toString()) x.controller.documentChanged();
      }),
      vscode.window.onDidChangeTextEditorSelection((e) => {
        const uri = e.textEditor.document.uri.toString();
        for (const x of this.entries) {
          if (x.uri === uri) {
            const p = e.selections[0].active;
            x.controller.cursorMoved({ line: p.line, character: p.character });
          }
        }
      }),
    );
  }

  dispose(): void {
    for (const x of this.entries) x.panel.dispose();
    for (const s of this.subs) s.dispose();
  }

  /** The time shown by the preview of `uri` (the newest if several), or 0. */
  timeOf(uri: vscode.Uri): number {
    let t = 0;
    for (const x of this.entries) if (x.uri === uri.toString()) t = x.time;
    return t;
  }

  /** Shows the time `time` in the previews of `uri` (the shared time moved in another view). */
  setTime(uri: string, time: number): void {
    for (const x of this.entries) {
      if (x.uri === uri) { x.time = time; void x.panel.webview.postMessage({ type: "setTime", time } satisfies ToWebview); }
    }
  }

  /** FDD: Focus / Unfocus: the previews of `uri` draw the floor grid in `object`'s CS (null: the world's). */
  focus(uri: string, object: string | null): boolean {
    let any = false;
    for (const x of this.entries) {
      if (x.uri === uri) { any = true; void x.panel.webview.postMessage({ type: "focus", object } satisfies ToWebview); }
    }
    return any;
  }

  /** Refreshes every preview (after the server restarted). */
  refreshAll(): void {
    for (const x of this.entries) void x.controller.refresh();
  }

  open(uri: vscode.Uri, column: vscode.ViewColumn): void {
    for (const x of this.entries) {
      if (x.uri === uri.toString()) {
        x.panel.reveal(column, true);
        return;
      }
    }
    const panel = vscode.window.createWebviewPanel(VIEW_TYPE, this.title(uri), { viewColumn: column, preserveFocus: true },
      this.webviewOptions());
    this.attach(panel, uri.toString());
  }

  async deserializeWebviewPanel(panel: vscode.WebviewPanel, state: unknown): Promise<void> {
    const uri = (state as Partial<PreviewState> | undefined)?.uri;
    if (typeof uri !== "string" || uri === "") {
      panel.dispose(); // nothing to follow: a panel from a different version of the extension
      return;
    }
    panel.webview.options = this.webviewOptions();
    panel.title = this.title(vscode.Uri.parse(uri));
    this.attach(panel, uri);
  }

  private title(uri: vscode.Uri): string {
    return `Preview ${uri.path.split("/").pop() ?? ""}`;
  }

  private webviewOptions(): vscode.WebviewOptions & vscode.WebviewPanelOptions {
    return { enableScripts: true, retainContextWhenHidden: false,
      localResourceRoots: [vscode.Uri.joinPath(this.context.extensionUri, "out"), vscode.Uri.joinPath(this.context.extensionUri, "media")] };
  }

  private attach(panel: vscode.WebviewPanel, uri: string): void {
    const post = (m: ToWebview) => { void panel.webview.postMessage(m); };
    const entry: Entry = { panel, uri, time: 0, controller: undefined as unknown as PreviewController };
    entry.controller = new PreviewController({
      uri,
      request: async <T>(method: "fdd/scene" | "fdd/frames", params: unknown): Promise<T> => {
        const c = this.client();
        if (!c || !c.isRunning()) throw new Error("the FDD language server is not running");
        return c.sendRequest<T>(method, params);
      },
      post,
      reveal: (range: LspRange) => void this.reveal(uri, range),
      onTime: (time) => { entry.time = time; this.onTime(time); this.shared?.setTime(uri, time); },
      setTimer: (fn, ms) => setTimeout(fn, ms),
      clearTimer: (h) => clearTimeout(h as NodeJS.Timeout),
      debounceMs: this.settings().debounceMs,
      log: (m) => this.log.appendLine(m),
    });
    panel.webview.html = this.html(panel.webview, uri);
    panel.iconPath = vscode.Uri.joinPath(this.context.extensionUri, "images", "fdd-file.svg");
    this.entries.add(entry);
    panel.webview.onDidReceiveMessage((m: unknown) => {
      if ((m as { type?: string })?.type === "ready") {
        post({ type: "document", uri, fileName: vscode.Uri.parse(uri).path.split("/").pop() ?? uri });
      }
      if ((m as { type?: string })?.type === "editObject" && this.shared) {
        this.shared.editObject(uri, m, entry.controller.scene);
        return;
      }
      void entry.controller.handle(m);
    });
    panel.onDidChangeViewState((e) => { if (e.webviewPanel.active) this.onTime(entry.time); });
    panel.onDidDispose(() => {
      entry.controller.dispose();
      this.entries.delete(entry);
      if (this.entries.size === 0) this.onTime(null);
    });
  }

  private async reveal(uri: string, range: LspRange): Promise<void> {
    const c = this.client();
    const r = c ? c.protocol2CodeConverter.asRange(range)
      : new vscode.Range(range.start.line, range.start.character, range.end.line, range.end.character);
    const target = vscode.Uri.parse(uri);
    const visible = vscode.window.visibleTextEditors.find((e) => e.document.uri.toString() === uri);
    const doc = visible?.document ?? (await vscode.workspace.openTextDocument(target));
    const editor = await vscode.window.showTextDocument(doc, { viewColumn: visible?.viewColumn ?? vscode.ViewColumn.One,
      selection: r, preserveFocus: false });
    editor.revealRange(r, vscode.TextEditorRevealType.InCenterIfOutsideViewport);
  }

  private html(webview: vscode.Webview, uri: string): string {
    const nonce = crypto.randomBytes(16).toString("base64");
    const script = webview.asWebviewUri(vscode.Uri.joinPath(this.context.extensionUri, "out", "webview.js"));
    const style = webview.asWebviewUri(vscode.Uri.joinPath(this.context.extensionUri, "media", "preview.css"));
    const esc = (s: string) => s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c] as string));
    const box = (id: string, label: string, title: string) =>
      `<label title="${title}"><input type="checkbox" id="opt-${id}"> ${label}</label>`;
    return `<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${webview.cspSource}; style-src ${webview.cspSource}; script-src 'nonce-${nonce}'; font-src ${webview.cspSource};">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="stylesheet" href="${style}"><title>FDD preview</title></head>
<body data-uri="${esc(uri)}" data-max-frames="${this.settings().maxFrames}">
<div class="bar">
  <button id="play" title="Play">▶</button>
  <button id="step-back" title="Previous frame">|◀</button>
  <button id="step-forward" title="Next frame">▶|</button>
  <input id="time" type="range" min="0" max="0" step="0.04" value="0" aria-label="Scene time">
  <span id="time-label">0.00 / 0.00 s</span>
  <label title="Loop"><input type="checkbox" id="loop"> loop</label>
  <select id="speed" title="Speed"><option value="0.25">¼×</option><option value="0.5">½×</option><option value="1">1×</option><option value="2">2×</option><option value="4">4×</option></select>
  <select id="camera" title="Camera"></select>
  <button id="fit" title="Fit the scene (double click)">Fit</button>
</div>
<div class="bar">
  ${box("grid", "floor", "Floor grid")} ${box("keys", "keys", "Keys")} ${box("axes", "CS", "Coordinate systems")}
  ${box("traces", "traces", "Paths over time")} ${box("bounds", "bounds", "Bounding boxes")}
  <span id="focus" title="FDD: Unfocus draws the grid in the world again"></span>
  <span id="status" data-errors="0"></span>
</div>
<canvas id="view" tabindex="0" aria-label="Scene wireframe"></canvas>
<script nonce="${nonce}" src="${script}"></script>
</body></html>`;
  }
}
