// Applies one gesture: asks the server's fdd/edit (docs/lsp.md) for the text edit and applies the
// returned WorkspaceEdit as one step of the document's undo stack (so Ctrl+Z undoes the gesture). A
// refused gesture shows the server's message and writes nothing.
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";
import type { EditOp } from "./scene";

export type EditOutcome = { ok: true } | { ok: false; message: string };

export async function applyGesture(client: LanguageClient | undefined, uri: string, op: EditOp,
  log: vscode.OutputChannel): Promise<EditOutcome> {
  const refuse = (message: string): EditOutcome => {
    log.appendLine(`fdd/edit ${op.op} refused: ${message}`);
    void vscode.window.showWarningMessage(`FDD: ${message}`);
    return { ok: false, message };
  };
  if (!client || !client.isRunning()) return refuse("the FDD language server is not running");
  const doc = vscode.workspace.textDocuments.find((d) => d.uri.toString() === uri)
    ?? await vscode.workspace.openTextDocument(vscode.Uri.parse(uri));
  let result: { edit: unknown };
  try {
    result = await client.sendRequest<{ edit: unknown }>("fdd/edit", { textDocument: { uri }, version: doc.version, ...op });
  } catch (e) {
    return refuse((e as Error).message);
  }
  const edit = await client.protocol2CodeConverter.asWorkspaceEdit(result.edit as never);
  if (!edit) return refuse("the server returned no edit");
  if (!(await vscode.workspace.applyEdit(edit))) return refuse("VS Code did not apply the edit (the text changed meanwhile?)");
  return { ok: true };
}
