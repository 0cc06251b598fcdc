// What the track view, the director and the player have in common on the VS Code side: the language
// client, the shared time, the output channel, and a webview panel's HTML shell (CSP with a nonce, the
// view's bundled script and media/views.css).
import * as crypto from "crypto";
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";
import type { ModelScene } from "./scene";
import type { SharedTime } from "./time";

export interface ViewHost {
  context: vscode.ExtensionContext;
  client(): LanguageClient | undefined;
  time: SharedTime;
  log: vscode.OutputChannel;
  fddc(): { command: string; args: string[] } | { missing: string };
}

export async function fetchScene(host: ViewHost, uri: string): Promise<ModelScene> {
  const c = host.client();
  if (!c || !c.isRunning()) throw new Error("the FDD language server is not running");
  return c.sendRequest<ModelScene>("fdd/scene", { textDocument: { uri } });
}

/** Calls `fn` `ms` after the last change of the document `uri` (a burst of keys asks once). */
export function onDocumentSettled(uri: string, ms: number, fn: () => void): vscode.Disposable {
  let timer: NodeJS.Timeout | undefined;
  const sub = vscode.workspace.onDidChangeTextDocument((e) => {
    if (e.document.uri.toString() !== uri) return;
    if (timer) clearTimeout(timer);
    timer = setTimeout(fn, ms);
  });
  return { dispose: () => { if (timer) clearTimeout(timer); sub.dispose(); } };
}

/** A view panel's page. `uri` (the document it shows) goes on the body as data-uri: the webview keeps
 * it in its state, so that the panel's serializer knows after a reload which document to follow. */
export function panelHtml(host: ViewHost, webview: vscode.Webview, script: string, title: string, body: string,
  uri = ""): string {
  const nonce = crypto.randomBytes(16).toString("base64");
  const js = webview.asWebviewUri(vscode.Uri.joinPath(host.context.extensionUri, "out", script));
  const css = webview.asWebviewUri(vscode.Uri.joinPath(host.context.extensionUri, "media", "views.css"));
  return `<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${webview.cspSource}; style-src ${webview.cspSource}; script-src 'nonce-${nonce}';">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="stylesheet" href="${css}"><title>${esc(title)}</title></head>
<body data-uri="${esc(uri)}">
${body}
<script nonce="${nonce}" src="${js}"></script>
</body></html>`;
}

const esc = (s: string) => s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" }[c] as string));

export function webviewOptions(host: ViewHost, extraRoots: vscode.Uri[] = []): vscode.WebviewOptions & vscode.WebviewPanelOptions {
  return { enableScripts: true, retainContextWhenHidden: true,
    localResourceRoots: [vscode.Uri.joinPath(host.context.extensionUri, "out"), vscode.Uri.joinPath(host.context.extensionUri, "media"),
      ...extraRoots] };
}

/** The column right of the document's preview (so a view opens beside it, never hiding it), else
 * beside the active editor. */
export function columnBesidePreview(): vscode.ViewColumn {
  for (const g of vscode.window.tabGroups.all) {
    for (const t of g.tabs) {
      if (t.input instanceof vscode.TabInputWebview && t.input.viewType.endsWith("fdd.preview")) return g.viewColumn + 1;
    }
  }
  return vscode.ViewColumn.Beside;
}

/** The last part of a document's path, for a panel's title. */
export function fileName(uri: string): string {
  return vscode.Uri.parse(uri).path.split("/").pop() || uri;
}

/** Sets up a view panel for the document `uri`: its HTML, messages, subscriptions, and removal from
 * the manager's map when it closes. */
export type AttachPanel = (panel: vscode.WebviewPanel, uri: string) => void;

/** The one panel of `viewType` for `uri`, beside the preview: an open one is revealed; else a new one,
 * titled `${title} ${file name}`, is kept in `panels` and set up by `attach`. */
export function openBesidePreview(panels: Map<string, vscode.WebviewPanel>, host: ViewHost, uri: string,
  viewType: string, title: string, attach: AttachPanel): void {
  const old = panels.get(uri);
  if (old) { old.reveal(undefined, true); return; }
  const panel = vscode.window.createWebviewPanel(viewType, `${title} ${fileName(uri)}`,
    { viewColumn: columnBesidePreview(), preserveFocus: true }, webviewOptions(host));
  panels.set(uri, panel);
  attach(panel, uri);
}

/** A panel VS Code restores after a reload (WebviewPanelSerializer): its webview state names the
 * document (panelHtml's data-uri); a panel without one, or for a document that already has its
 * panel, is closed. */
export function restorePanel(panels: Map<string, vscode.WebviewPanel>, host: ViewHost, panel: vscode.WebviewPanel,
  state: unknown, title: string, attach: AttachPanel): void {
  const uri = (state as { uri?: unknown } | undefined)?.uri;
  if (typeof uri !== "string" || uri === "" || panels.has(uri)) { panel.dispose(); return; }
  panel.webview.options = webviewOptions(host);
  panel.title = `${title} ${fileName(uri)}`;
  panels.set(uri, panel);
  attach(panel, uri);
}

/** The .fdd document a command acts on: its argument, else the active editor's. */
export function targetUri(arg: unknown): string | undefined {
  if (arg instanceof vscode.Uri) return arg.toString();
  if (typeof arg === "string") return vscode.Uri.parse(arg).toString();
  const doc = vscode.window.activeTextEditor?.document;
  if (doc?.languageId === "fdd") return doc.uri.toString();
  const vis = vscode.window.visibleTextEditors.find((e) => e.document.languageId === "fdd");
  if (vis) return vis.document.uri.toString();
  void vscode.window.showErrorMessage("FDD: open an .fdd file first.");
  return undefined;
}

/** Shows the text of `range` in `uri`'s editor without taking the focus from the view. */
export async function revealRange(host: ViewHost, uri: string, range: { start: { line: number; character: number }; end: { line: number; character: number } }): Promise<void> {
  const c = host.client();
  const r = c ? c.protocol2CodeConverter.asRange(range)
    : new vscode.Range(range.start.line, range.start.character, range.end.line, range.end.character);
  const visible = vscode.window.visibleTextEditors.find((e) => e.document.uri.toString() === uri);
  const doc = visible?.document ?? (await vscode.workspace.openTextDocument(vscode.Uri.parse(uri)));
  const editor = await vscode.window.showTextDocument(doc, { viewColumn: visible?.viewColumn ?? vscode.ViewColumn.One,
    selection: r, preserveFocus: true });
  editor.revealRange(r, vscode.TextEditorRevealType.InCenterIfOutsideViewport);
}
