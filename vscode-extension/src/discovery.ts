// Which command starts the language server, in the order issue 12 fixes: the setting fdd.server.path,
// else the workspace's .venv (its fdd-lsp script, else its python -m fdd_lsp), else the Python
// extension's selected interpreter, else python3 -m fdd_lsp. Pure: the file system, the Python extension
// and the probe that a Python has fdd_lsp are injected, so the order is unit-tested.
import * as path from "path";

export type Source = "setting" | "venv" | "python-extension" | "python3";

export interface Command { command: string; args: string[] }

export interface ServerCommand extends Command {
  source: Source;
  /** The same environment's fddc (the CLI the render/cross-check commands run), or why there is none. */
  fddc: Command | { missing: string };
  /** What to tell a person about where it came from. */
  description: string;
}

export interface DiscoveryEnv {
  /** fdd.server.path ("" when unset) and fdd.server.args. */
  settingPath: string;
  settingArgs: string[];
  workspaceFolders: string[];
  platform: NodeJS.Platform;
  isFile(p: string): boolean;
  /** The Python extension's interpreter for a folder, or undefined (extension absent or none selected). */
  pythonExtensionInterpreter(): Promise<string | undefined>;
  /** Whether this Python imports fdd_lsp (runs `python -c "import fdd_lsp"`). */
  hasModule(python: string): Promise<boolean>;
  /** Resolves a bare command name on PATH; undefined when not found. */
  which(name: string): string | undefined;
}

export class DiscoveryError extends Error {
  constructor(message: string, readonly tried: string[]) { super(message); }
}

const isPythonName = (p: string): boolean => /^python(\d+(\.\d+)*)?(\.exe)?$/i.test(path.basename(p));

function bin(env: DiscoveryEnv, venv: string, name: string): string {
  return env.platform === "win32" ? path.join(venv, "Scripts", `${name}.exe`) : path.join(venv, "bin", name);
}

function fromPython(python: string, source: Source, description: string, extra: string[]): ServerCommand {
  return { command: python, args: ["-m", "fdd_lsp", ...extra], source, description,
    fddc: { command: python, args: ["-m", "fdd_engine.cli"] } };
}

/** The fddc beside an fdd-lsp script (same bin folder); else that folder's python -m fdd_engine.cli. */
function fddcBeside(env: DiscoveryEnv, script: string): Command | { missing: string } {
  const dir = path.dirname(script);
  const ext = env.platform === "win32" ? ".exe" : "";
  const fddc = path.join(dir, `fddc${ext}`);
  if (env.isFile(fddc)) return { command: fddc, args: [] };
  const py = path.join(dir, `python${ext}`);
  if (env.isFile(py)) return { command: py, args: ["-m", "fdd_engine.cli"] };
  return { missing: `there is no fddc (nor python) next to ${script}, so the CLI commands cannot run` };
}

function expand(p: string, folders: string[]): string {
  const first = folders[0] ?? "";
  let out = p.replace(/\$\{workspaceFolder\}/g, first);
  if (out.startsWith("~/")) out = path.join(process.env.HOME ?? "~", out.slice(2));
  if (!path.isAbsolute(out) && out.includes(path.sep) && first) out = path.join(first, out);
  return out;
}

export async function discoverServer(env: DiscoveryEnv): Promise<ServerCommand> {
  const tried: string[] = [];
  const extra = env.settingArgs;
  // 1. The setting: used alone. A setting that does not work is an error, never passed over silently.
  if (env.settingPath.trim() !== "") {
    const given = expand(env.settingPath.trim(), env.workspaceFolders);
    const resolved = path.isAbsolute(given) ? given : env.which(given);
    tried.push(`fdd.server.path = ${env.settingPath}`);
    if (!resolved || !env.isFile(resolved)) {
      throw new DiscoveryError(`fdd.server.path is '${env.settingPath}', which is not a file`, tried);
    }
    if (isPythonName(resolved)) {
      if (!(await env.hasModule(resolved))) {
        throw new DiscoveryError(`fdd.server.path is the Python '${resolved}', which cannot import fdd_lsp`, tried);
      }
      return fromPython(resolved, "setting", `${resolved} -m fdd_lsp (fdd.server.path)`, extra);
    }
    return { command: resolved, args: [...extra], source: "setting", description: `${resolved} (fdd.server.path)`,
      fddc: fddcBeside(env, resolved) };
  }
  // 2. The workspace's .venv: its fdd-lsp script, else its Python with fdd_lsp.
  for (const folder of env.workspaceFolders) {
    const venv = path.join(folder, ".venv");
    const script = bin(env, venv, "fdd-lsp");
    tried.push(script);
    if (env.isFile(script)) {
      return { command: script, args: [...extra], source: "venv", description: `${script} (the workspace's .venv)`,
        fddc: fddcBeside(env, script) };
    }
    const py = bin(env, venv, "python");
    tried.push(`${py} -m fdd_lsp`);
    if (env.isFile(py) && (await env.hasModule(py))) {
      return fromPython(py, "venv", `${py} -m fdd_lsp (the workspace's .venv)`, extra);
    }
  }
  // 3. The Python extension's selected interpreter.
  const selected = await env.pythonExtensionInterpreter();
  if (selected) {
    tried.push(`${selected} -m fdd_lsp (the Python extension's interpreter)`);
    if (await env.hasModule(selected)) {
      return fromPython(selected, "python-extension", `${selected} -m fdd_lsp (the Python extension's interpreter)`, extra);
    }
  }
  // 4. python3 on PATH.
  const py3 = env.which(env.platform === "win32" ? "python" : "python3");
  tried.push("python3 -m fdd_lsp");
  if (py3 && (await env.hasModule(py3))) return fromPython(py3, "python3", `${py3} -m fdd_lsp (PATH)`, extra);
  throw new DiscoveryError("the FDD language server (fdd-lsp) was not found", tried);
}
