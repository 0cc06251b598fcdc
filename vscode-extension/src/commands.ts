// Render Frame, Render Film, Cross-check with Mitsuba, Export Mitsuba Scene: each runs the fddc of the
// server's environment on the saved file, shows the result in a tab, and shows a failure as a
// notification with the diagnostic's position (and a button that goes there).
import * as fs from "fs";
import * as path from "path";
import * as vscode from "vscode";
import type { Command } from "./discovery";
import {
  CliDiagnostic, RenderOptions, crosscheckArgs, failureMessage, mitsubaArgs, parseCrosscheck, parseDiagnostics,
  renderFilmArgs, renderFrameArgs, runFddc,
} from "./fddc";

export interface CommandDeps {
  context: vscode.ExtensionContext;
  fddc(): Command | { missing: string };
  time(uri: vscode.Uri): number;
  /** The scene's duration and fps as the server sees them (fdd/scene: the engine's scene duration). */
  sceneTiming(uri: vscode.Uri): Promise<{ duration: number; fps: number }>;
  render(): RenderOptions & { filmFrames: number };
  log: vscode.OutputChannel;
}

/** The document a command works on: its argument (a Uri or URI string, as the server's code lenses
 * pass it), else the active editor's. */
async function targetDocument(arg: unknown): Promise<vscode.TextDocument | undefined> {
  const uri = arg instanceof vscode.Uri ? arg : typeof arg === "string" ? vscode.Uri.parse(arg) : undefined;
  const doc = uri ? await vscode.workspace.openTextDocument(uri) : vscode.window.activeTextEditor?.document;
  if (!doc || doc.languageId !== "fdd") {
    void vscode.window.showErrorMessage("FDD: open an .fdd file first.");
    return undefined;
  }
  if (doc.uri.scheme !== "file") {
    void vscode.window.showErrorMessage("FDD: the CLI commands work on files on disk; save the scene first.");
    return undefined;
  }
  if (doc.isDirty && !(await doc.save())) return undefined; // fddc reads the file, so it must be saved
  return doc;
}

/** A time passed with the command (a code lens's second argument); undefined: use the preview's. */
function timeArg(at: unknown): number | undefined {
  if (at === undefined || at === null) return undefined;
  if (typeof at !== "number" || !Number.isFinite(at)) throw new Error(`FDD: the time argument must be a number of seconds, got ${JSON.stringify(at)}`);
  return at;
}

function outDir(deps: CommandDeps, doc: vscode.TextDocument, what: string): string {
  const base = deps.context.storageUri ?? deps.context.globalStorageUri;
  const stem = path.basename(doc.uri.fsPath, ".fdd");
  const dir = path.join(base.fsPath, what, `${stem}-${Date.now()}`);
  fs.mkdirSync(dir, { recursive: true });
  return dir;
}

async function showFailure(what: string, doc: vscode.TextDocument, stderr: string, code: number | null): Promise<void> {
  const message = failureMessage(what, stderr, code);
  const diag: CliDiagnostic | undefined = parseDiagnostics(stderr).find((d) => d.severity === "error");
  if (!diag) {
    void vscode.window.showErrorMessage(`FDD: ${message}`);
    return;
  }
  const pick = await vscode.window.showErrorMessage(`FDD: ${message}`, "Go to Error");
  if (pick) {
    const pos = new vscode.Position(diag.line - 1, diag.column - 1);
    await vscode.window.showTextDocument(doc, { selection: new vscode.Range(pos, pos) });
  }
}

function needFddc(deps: CommandDeps): Command | undefined {
  const c = deps.fddc();
  if ("missing" in c) {
    void vscode.window.showErrorMessage(`FDD: ${c.missing}.`);
    return undefined;
  }
  return c;
}

async function run(deps: CommandDeps, fddc: Command, args: string[], doc: vscode.TextDocument, cancel?: vscode.CancellationToken) {
  deps.log.appendLine(`$ ${[fddc.command, ...fddc.args, ...args].join(" ")}`);
  const r = await runFddc(fddc, args, path.dirname(doc.uri.fsPath),
    cancel ? { onCancel: (fn) => cancel.onCancellationRequested(fn) } : undefined);
  if (r.stderr.trim()) deps.log.appendLine(r.stderr.trimEnd());
  return r;
}

export function registerCommands(deps: CommandDeps): vscode.Disposable[] {
  const reg = vscode.commands.registerCommand;
  return [
    reg("fdd.renderFrame", async (arg?: unknown, at?: unknown) => {
      const doc = await targetDocument(arg);
      const fddc = doc && needFddc(deps);
      if (!doc || !fddc) return;
      const t = timeArg(at) ?? deps.time(doc.uri);
      const out = path.join(outDir(deps, doc, "frames"), `t${t.toFixed(2)}.png`);
      const r = await vscode.window.withProgress({ location: vscode.ProgressLocation.Notification, title: `FDD: rendering t = ${t.toFixed(2)} s` },
        () => run(deps, fddc, renderFrameArgs(doc.uri.fsPath, t, out, deps.render()), doc));
      if (r.code !== 0) return showFailure("Render Frame", doc, r.stderr, r.code);
      await vscode.commands.executeCommand("vscode.open", vscode.Uri.file(out), vscode.ViewColumn.Beside);
    }),
    reg("fdd.renderFilm", async (arg?: unknown) => {
      const doc = await targetDocument(arg);
      const fddc = doc && needFddc(deps);
      if (!doc || !fddc) return;
      let duration: number, fps: number;
      try {
        ({ duration, fps } = await deps.sceneTiming(doc.uri));
      } catch (e) {
        void vscode.window.showErrorMessage(`FDD: Render Film needs the scene's duration from the language server: ${(e as Error).message}`);
        return;
      }
      const o = deps.render();
      const frames = o.filmFrames > 0 ? o.filmFrames : Math.max(1, Math.round(duration * fps) + 1);
      const dir = outDir(deps, doc, "films");
      const r = await vscode.window.withProgress({ location: vscode.ProgressLocation.Notification, title: "FDD: rendering the film", cancellable: true },
        async (progress, token) => {
          let done = 0;
          const timer = setInterval(() => {
            const n = fs.readdirSync(dir).filter((f) => /^\d{4}\.png$/.test(f)).length;
            if (n > done) { progress.report({ increment: ((n - done) * 100) / frames, message: `${n} of ${frames} frames` }); done = n; }
          }, 300);
          try {
            return await run(deps, fddc, renderFilmArgs(doc.uri.fsPath, 0, duration, frames, dir, o), doc, token);
          } finally {
            clearInterval(timer);
          }
        });
      if (r.cancelled) { void vscode.window.showInformationMessage("FDD: film rendering cancelled."); return; }
      if (r.code !== 0) return showFailure("Render Film", doc, r.stderr, r.code);
      await vscode.commands.executeCommand("vscode.open", vscode.Uri.file(path.join(dir, "preview.gif")), vscode.ViewColumn.Beside);
      await vscode.commands.executeCommand("vscode.open", vscode.Uri.file(path.join(dir, "contact.png")), vscode.ViewColumn.Beside);
    }),
    reg("fdd.crosscheck", async (arg?: unknown, at?: unknown) => {
      const doc = await targetDocument(arg);
      const fddc = doc && needFddc(deps);
      if (!doc || !fddc) return;
      const t = timeArg(at) ?? deps.time(doc.uri);
      const dir = outDir(deps, doc, "crosscheck");
      const r = await vscode.window.withProgress({ location: vscode.ProgressLocation.Notification, title: `FDD: cross-checking t = ${t.toFixed(2)} s with Mitsuba` },
        () => run(deps, fddc, crosscheckArgs(doc.uri.fsPath, t, dir, deps.render()), doc));
      // Exit 1 with JSON is a comparison below the threshold: still a result to show.
      let result;
      try {
        result = parseCrosscheck(r.stdout);
      } catch {
        return showFailure("Cross-check", doc, r.stderr, r.code);
      }
      showCrosscheck(deps.context, path.basename(doc.uri.fsPath), dir, result);
    }),
    reg("fdd.exportMitsuba", async (arg?: unknown, at?: unknown) => {
      const doc = await targetDocument(arg);
      const fddc = doc && needFddc(deps);
      if (!doc || !fddc) return;
      const t = timeArg(at) ?? deps.time(doc.uri);
      const target = await vscode.window.showSaveDialog({
        defaultUri: vscode.Uri.file(doc.uri.fsPath.replace(/\.fdd$/, "") + `_t${t.toFixed(2)}.xml`),
        filters: { "Mitsuba scene": ["xml"] }, title: `Export the frame at t = ${t.toFixed(2)} s as a Mitsuba 3 scene` });
      if (!target) return;
      const r = await run(deps, fddc, mitsubaArgs(doc.uri.fsPath, t, target.fsPath), doc);
      if (r.code !== 0) return showFailure("Export Mitsuba Scene", doc, r.stderr, r.code);
      await vscode.window.showTextDocument(target, { viewColumn: vscode.ViewColumn.Beside, preview: true });
    }),
  ];
}

function showCrosscheck(context: vscode.ExtensionContext, name: string, dir: string, r: ReturnType<typeof parseCrosscheck>): void {
  const panel = vscode.window.createWebviewPanel("fdd.crosscheck", `Cross-check ${name} t=${r.time}`, vscode.ViewColumn.Beside,
    { enableScripts: false, localResourceRoots: [vscode.Uri.file(dir)] });
  const img = (role: string, label: string) => r.paths[role]
    ? `<figure><img src="${panel.webview.asWebviewUri(vscode.Uri.file(r.paths[role]))}" alt="${label}"><figcaption>${label}</figcaption></figure>` : "";
  const verdict = r.passed ? "PASS" : "FAIL";
  panel.webview.html = `<!DOCTYPE html><html><head><meta charset="utf-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; img-src ${panel.webview.cspSource}; style-src 'unsafe-inline';">
<style>body{font-family:var(--vscode-font-family);color:var(--vscode-foreground)} .row{display:flex;flex-wrap:wrap;gap:12px}
figure{margin:0} img{max-width:420px;image-rendering:pixelated;border:1px solid var(--vscode-panel-border)} .fail{color:var(--vscode-errorForeground)}
.pass{color:var(--vscode-testing-iconPassed)}</style></head><body>
<h2 class="${r.passed ? "pass" : "fail"}" id="verdict">${verdict}: PSNR ${r.psnr.toFixed(2)} dB (threshold ${r.threshold_db} dB), FLIP ${r.flip.toFixed(4)}, MAE ${r.mean_abs_error.toFixed(5)}</h2>
<p>Mitsuba variant ${r.variant}; ${r.size[0]}×${r.size[1]}, ${r.spp} spp.${r.notes.map((n) => ` ${n}`).join("")}</p>
<div class="row">${img("engine", "FDD engine")}${img("mitsuba", "Mitsuba 3")}</div>
<div class="row">${img("diff", "difference heat-map")}${img("flip", "FLIP error map")}</div>
</body></html>`;
}
