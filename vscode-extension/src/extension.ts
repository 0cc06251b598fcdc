// The FDD extension: starts the language server (discovery.ts), shows its state and the preview's
// time in the status bar, and registers the preview and the CLI commands.
import { execFile } from "child_process";
import * as fs from "fs";
import * as vscode from "vscode";
import { LanguageClient, LanguageClientOptions, ServerOptions, State, TransportKind } from "vscode-languageclient/node";
import { registerCommands } from "./commands";
import { DiscoveryError, ServerCommand, discoverServer } from "./discovery";
import { PreviewManager, VIEW_TYPE } from "./preview/panel";
import { FddSettings, initializationOptions, readSettings } from "./settings";
import { registerViews } from "./views/register";


let client: LanguageClient | undefined;
let server: ServerCommand | undefined;
let status: vscode.StatusBarItem;
let output: vscode.LogOutputChannel;
let serverState = "starting";
let previewTime: number | null = null;
/** The views (views/register.ts) refresh when the server (re)starts. */
let serverReadyHook = (): void => {};

function settings(): FddSettings {
  return readSettings(<T>(key: string, fallback: T) => vscode.workspace.getConfiguration("fdd").get<T>(key, fallback));
}

function updateStatus(): void {
  const icon = serverState === "running" ? "$(check)" : serverState === "starting" ? "$(sync~spin)" : "$(error)";
  const time = previewTime === null ? "" : `  t = ${previewTime.toFixed(2)} s`;
  status.text = `${icon} FDD${time}`;
  status.tooltip = `FDD language server: ${serverState}${server ? `\n${server.description}` : ""}\nClick to show the output.`;
  status.backgroundColor = serverState === "stopped" || serverState === "not found"
    ? new vscode.ThemeColor("statusBarItem.errorBackground") : undefined;
}

function setState(s: string): void {
  serverState = s;
  updateStatus();
}

function hasModule(python: string): Promise<boolean> {
  return new Promise((resolve) => {
    execFile(python, ["-c", "import fdd_lsp"], { timeout: 20000 }, (err) => resolve(!err));
  });
}

function which(name: string): string | undefined {
  for (const dir of (process.env.PATH ?? "").split(process.platform === "win32" ? ";" : ":")) {
    const p = `${dir}/${name}`;
    try {
      fs.accessSync(p, fs.constants.X_OK);
      return p;
    } catch { /* next */ }
  }
  return undefined;
}

async function pythonExtensionInterpreter(): Promise<string | undefined> {
  const ext = vscode.extensions.getExtension("ms-python.python");
  if (!ext) return undefined;
  try {
    const api = (await ext.activate()) as { environments?: { getActiveEnvironmentPath(r?: vscode.Uri): { path: string };
      resolveEnvironment(p: unknown): Promise<{ executable: { uri?: vscode.Uri } } | undefined> } };
    const envs = api.environments;
    if (!envs) return undefined;
    const active = envs.getActiveEnvironmentPath(vscode.workspace.workspaceFolders?.[0]?.uri);
    const resolved = await envs.resolveEnvironment(active);
    return resolved?.executable.uri?.fsPath ?? active.path;
  } catch (e) {
    output.appendLine(`The Python extension did not give its interpreter: ${(e as Error).message}`);
    return undefined;
  }
}

async function startClient(context: vscode.ExtensionContext, previews: PreviewManager): Promise<void> {
  const s = settings();
  setState("starting");
  try {
    server = await discoverServer({
      settingPath: s.serverPath, settingArgs: s.serverArgs,
      workspaceFolders: (vscode.workspace.workspaceFolders ?? []).filter((f) => f.uri.scheme === "file").map((f) => f.uri.fsPath),
      platform: process.platform,
      isFile: (p) => { try { return fs.statSync(p).isFile(); } catch { return false; } },
      pythonExtensionInterpreter, hasModule, which,
    });
  } catch (e) {
    server = undefined;
    setState("not found");
    const tried = e instanceof DiscoveryError ? e.tried : [];
    output.appendLine(`${(e as Error).message}. Tried, in order:\n  ${tried.join("\n  ")}`);
    // Not awaited: activation must not wait for a person to answer.
    void vscode.window.showErrorMessage(
      `FDD: ${(e as Error).message}. Install fdd into the workspace's .venv (pip install -e .) or set fdd.server.path.`,
      "How to install", "Open Settings", "Show Output").then((pick) => {
      if (pick === "How to install") showInstall(context);
      else if (pick === "Open Settings") void vscode.commands.executeCommand("workbench.action.openSettings", "fdd.server.path");
      else if (pick === "Show Output") output.show();
    });
    return;
  }
  output.appendLine(`Starting the FDD language server: ${server.description}`);
  const serverOptions: ServerOptions = { command: server.command, args: server.args, transport: TransportKind.stdio,
    options: { cwd: vscode.workspace.workspaceFolders?.[0]?.uri.fsPath } };
  const clientOptions: LanguageClientOptions = {
    documentSelector: [{ language: "fdd" }],
    outputChannel: output,
    traceOutputChannel: output,
    initializationOptions: initializationOptions(s),
    synchronize: { configurationSection: "fdd" },
  };
  client = new LanguageClient("fdd", "FDD Language Server", serverOptions, clientOptions);
  client.onDidChangeState((e) => {
    setState(e.newState === State.Running ? "running" : e.newState === State.Starting ? "starting" : "stopped");
    if (e.newState === State.Running) { previews.refreshAll(); serverReadyHook(); }
  });
  try {
    await client.start();
  } catch (e) {
    setState("stopped");
    void vscode.window.showErrorMessage(`FDD: the language server (${server.description}) did not start: ${(e as Error).message}`,
      "How to install", "Show Output").then((pick) => {
      if (pick === "How to install") showInstall(context);
      else if (pick === "Show Output") output.show();
    });
  }
}

/** The extension's README (shipped in the .vsix, so it works offline) at its install section. */
function showInstall(context: vscode.ExtensionContext): void {
  void vscode.commands.executeCommand("markdown.showPreview", vscode.Uri.joinPath(context.extensionUri, "README.md"));
}

async function stopClient(): Promise<void> {
  const c = client;
  client = undefined;
  if (c) {
    try { await c.stop(); } catch (e) { output.appendLine(`stopping the server: ${(e as Error).message}`); }
  }
}

export async function activate(context: vscode.ExtensionContext): Promise<void> {
  output = vscode.window.createOutputChannel("FDD", { log: true });
  status = vscode.window.createStatusBarItem("fdd.status", vscode.StatusBarAlignment.Left, 10);
  status.name = "FDD";
  status.command = "fdd.showOutput";
  updateStatus();
  status.show();
  const views = registerViews(context, () => client, output,
    () => server?.fddc ?? { missing: "the FDD language server has not been found (see the FDD output)" });
  const previews = new PreviewManager(context, () => client, output,
    () => { const s = settings(); return { debounceMs: s.debounceMs, maxFrames: s.maxFrames }; },
    (t) => { previewTime = t; updateStatus(); }, views.preview);
  views.attachPreviews(previews);
  serverReadyHook = views.serverReady;
  const activeFdd = (arg?: unknown): vscode.Uri | undefined => {
    if (arg instanceof vscode.Uri) return arg;
    if (typeof arg === "string") return vscode.Uri.parse(arg);
    const field = (arg as { uri?: unknown } | undefined)?.uri; // {uri: "file:///…"}, as a code lens may pass it
    if (typeof field === "string") return vscode.Uri.parse(field);
    const doc = vscode.window.activeTextEditor?.document;
    if (doc?.languageId === "fdd") return doc.uri;
    void vscode.window.showErrorMessage("FDD: open an .fdd file to preview it.");
    return undefined;
  };
  context.subscriptions.push(
    output, status, previews, ...views.disposables,
    vscode.window.registerWebviewPanelSerializer(VIEW_TYPE, previews),
    vscode.commands.registerCommand("fdd.showOutput", () => output.show()),
    vscode.commands.registerCommand("fdd.restartServer", async () => {
      await stopClient();
      await startClient(context, previews);
    }),
    vscode.commands.registerCommand("fdd.openPreview", (arg?: unknown) => {
      const uri = activeFdd(arg);
      if (uri) previews.open(uri, vscode.ViewColumn.Active);
    }),
    vscode.commands.registerCommand("fdd.openPreviewToSide", (arg?: unknown) => {
      const uri = activeFdd(arg);
      if (uri) previews.open(uri, vscode.ViewColumn.Beside);
    }),
    // The server's code lens: arguments [uri] (docs/lsp.md).
    vscode.commands.registerCommand("fdd.preview", (arg?: unknown) => {
      const uri = activeFdd(Array.isArray(arg) ? arg[0] : arg);
      if (uri) previews.open(uri, vscode.ViewColumn.Beside);
    }),
    ...registerCommands({ context, fddc: () => server?.fddc ?? { missing: "the FDD language server has not been found (see the FDD output)" }, time: (u) => previews.timeOf(u),
      sceneTiming: async (u) => {
        if (!client?.isRunning()) throw new Error("the server is not running");
        const s = await client.sendRequest<{ duration: number; fps: number; errors: number }>("fdd/scene", { textDocument: { uri: u.toString() } });
        if (s.errors > 0) throw new Error(`the scene has ${s.errors} error${s.errors === 1 ? "" : "s"}`);
        if (!(s.duration > 0) || !(s.fps > 0)) throw new Error(`the scene's duration (${s.duration}) or fps (${s.fps}) is not positive`);
        return { duration: s.duration, fps: s.fps };
      },
      render: () => { const s = settings(); return { size: s.renderSize, spp: s.renderSpp, filmFrames: s.filmFrames }; }, log: output }),
    vscode.workspace.onDidChangeConfiguration(async (e) => {
      if (e.affectsConfiguration("fdd.server")) {
        await stopClient();
        await startClient(context, previews);
      }
    }),
  );
  await startClient(context, previews);
}

export async function deactivate(): Promise<void> {
  await stopClient();
}
