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

export function panelHtml(host: ViewHost, webview: vscode.Webview, script: string, title: string, body: string,
  extraImg = ""): string {
  const nonce = crypto.randomBytes(16).toString("base64");
  const js = webview.asWebviewUri(vscode.Uri.joinPath(host.context.extensionUri, "out", script));
  const css = webview.asWebviewUri(vscode.Uri.joinPath(host.context.extensionUri, "media", "views.css"));
  return `<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${webview.cspSource} ${extraImg}; style-src ${webview.cspSource}; script-src 'nonce-${nonce}';">
<meta name="viewport" content="width=device-width, initial-scale=1">
<link rel="stylesheet" href="${css}"><title>${title}</title></head>
<body>
${body}
<script nonce="${nonce}" src="${js}"></script>
</body></html>`;
}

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
