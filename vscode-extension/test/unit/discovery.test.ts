import assert from "node:assert/strict";
import * as path from "node:path";
import { test } from "node:test";
import { DiscoveryEnv, DiscoveryError, discoverServer } from "../../src/discovery";

const WS = "/ws";
function env(over: Partial<DiscoveryEnv> & { files?: string[]; withModule?: string[]; onPath?: Record<string, string> }): DiscoveryEnv {
  const files = new Set(over.files ?? []);
  const mods = new Set(over.withModule ?? []);
  return {
    settingPath: "", settingArgs: [], workspaceFolders: [WS], platform: "linux",
    isFile: (p) => files.has(p),
    pythonExtensionInterpreter: async () => undefined,
    hasModule: async (py) => mods.has(py),
    which: (n) => over.onPath?.[n],
    ...over,
  };
}

test("1. the setting wins over everything, a script gets its fddc from the same folder", async () => {
  const s = await discoverServer(env({ settingPath: "/opt/fdd/bin/fdd-lsp", settingArgs: ["--log", "x"],
    files: ["/opt/fdd/bin/fdd-lsp", "/opt/fdd/bin/fddc", `${WS}/.venv/bin/fdd-lsp`] }));
  assert.equal(s.source, "setting");
  assert.equal(s.command, "/opt/fdd/bin/fdd-lsp");
  assert.deepEqual(s.args, ["--log", "x"]);
  assert.deepEqual(s.fddc, { command: "/opt/fdd/bin/fddc", args: [] });
  const lone = await discoverServer(env({ settingPath: "/x/fdd-lsp", files: ["/x/fdd-lsp"] }));
  assert.match((lone.fddc as { missing: string }).missing, /no fddc/);
});

test("1. a setting naming a Python runs -m fdd_lsp and python -m fdd_engine.cli", async () => {
  const s = await discoverServer(env({ settingPath: "${workspaceFolder}/env/bin/python3", files: [`${WS}/env/bin/python3`],
    withModule: [`${WS}/env/bin/python3`] }));
  assert.equal(s.command, `${WS}/env/bin/python3`);
  assert.deepEqual(s.args, ["-m", "fdd_lsp"]);
  assert.deepEqual(s.fddc, { command: `${WS}/env/bin/python3`, args: ["-m", "fdd_engine.cli"] });
});

test("1. a broken setting is an error, not a silent fall-through to the .venv", async () => {
  await assert.rejects(discoverServer(env({ settingPath: "/nope/fdd-lsp", files: [`${WS}/.venv/bin/fdd-lsp`] })),
    (e: unknown) => e instanceof DiscoveryError && /not a file/.test(e.message));
  await assert.rejects(discoverServer(env({ settingPath: "/usr/bin/python3", files: ["/usr/bin/python3"] })),
    /cannot import fdd_lsp/);
});

test("2. the workspace's .venv: fdd-lsp first, then its python -m fdd_lsp", async () => {
  const a = await discoverServer(env({ files: [`${WS}/.venv/bin/fdd-lsp`, `${WS}/.venv/bin/fddc`, `${WS}/.venv/bin/python`],
    withModule: [`${WS}/.venv/bin/python`, "/usr/bin/python3"], onPath: { python3: "/usr/bin/python3" } }));
  assert.equal(a.source, "venv");
  assert.equal(a.command, `${WS}/.venv/bin/fdd-lsp`);
  assert.deepEqual(a.fddc, { command: `${WS}/.venv/bin/fddc`, args: [] });
  const b = await discoverServer(env({ files: [`${WS}/.venv/bin/python`], withModule: [`${WS}/.venv/bin/python`] }));
  assert.equal(b.command, `${WS}/.venv/bin/python`);
  assert.deepEqual(b.args, ["-m", "fdd_lsp"]);
});

test("2. on Windows the .venv keeps its scripts in Scripts\\", async () => {
  const script = path.join(WS, ".venv", "Scripts", "fdd-lsp.exe");
  const s = await discoverServer(env({ platform: "win32", files: [script, path.join(WS, ".venv", "Scripts", "fddc.exe")] }));
  assert.equal(s.command, script);
});

test("3. then the Python extension's interpreter, 4. then python3 on PATH", async () => {
  const viaExt = await discoverServer(env({ pythonExtensionInterpreter: async () => "/home/u/.pyenv/bin/python",
    withModule: ["/home/u/.pyenv/bin/python", "/usr/bin/python3"], onPath: { python3: "/usr/bin/python3" } }));
  assert.equal(viaExt.source, "python-extension");
  assert.equal(viaExt.command, "/home/u/.pyenv/bin/python");
  // The extension's Python lacks fdd_lsp: python3 is next.
  const py3 = await discoverServer(env({ pythonExtensionInterpreter: async () => "/x/python", withModule: ["/usr/bin/python3"],
    onPath: { python3: "/usr/bin/python3" } }));
  assert.equal(py3.source, "python3");
  assert.deepEqual(py3.args, ["-m", "fdd_lsp"]);
});

test("none works: one error listing every place tried, in order", async () => {
  await assert.rejects(discoverServer(env({ onPath: { python3: "/usr/bin/python3" }, pythonExtensionInterpreter: async () => "/x/py" })),
    (e: unknown) => {
      assert.ok(e instanceof DiscoveryError);
      assert.deepEqual(e.tried, [`${WS}/.venv/bin/fdd-lsp`, `${WS}/.venv/bin/python -m fdd_lsp`,
        "/x/py -m fdd_lsp (the Python extension's interpreter)", "python3 -m fdd_lsp"]);
      return true;
    });
});
