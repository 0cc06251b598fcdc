import assert from "node:assert/strict";
import { test } from "node:test";
import { initializationOptions, readSettings } from "../../src/settings";

const from = (values: Record<string, unknown>) =>
  readSettings(<T>(key: string, fallback: T) => (key in values ? (values[key] as T) : fallback));

test("defaults, and what the server receives as initialization options", () => {
  const s = from({});
  assert.equal(s.serverPath, "");
  assert.equal(s.trace, "off");
  assert.equal(s.debounceMs, 200);
  assert.deepEqual(initializationOptions(s), { diagnostics: { warnings: true }, preview: { maxFrames: 301 },
    render: { size: null, spp: 4 } });
});

test("values are checked and clamped to their documented ranges", () => {
  const s = from({ "preview.debounceMs": 50, "preview.maxFrames": 5000, "render.size": "640x480", "render.spp": 0,
    "diagnostics.warnings": false, "trace.server": "verbose" });
  assert.equal(s.debounceMs, 150);
  assert.equal(s.maxFrames, 2000);
  assert.equal(s.renderSpp, 1);
  assert.equal(s.trace, "verbose");
  assert.deepEqual(initializationOptions(s), { diagnostics: { warnings: false }, preview: { maxFrames: 2000 },
    render: { size: "640x480", spp: 1 } });
  assert.throws(() => from({ "render.size": "big" }), /WxH/);
  assert.throws(() => from({ "trace.server": "loud" }), /off, messages or verbose/);
  assert.throws(() => from({ "server.args": "--x" }), /list of strings/);
});
