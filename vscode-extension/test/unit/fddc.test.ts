import assert from "node:assert/strict";
import { test } from "node:test";
import { crosscheckArgs, failureMessage, parseCrosscheck, parseDiagnostics, renderFilmArgs, renderFrameArgs } from "../../src/fddc";

const STDERR = `/w/bad.fdd:1:1: warning W501: no light in the scene
    sphere ball radius {
    ^^^^
/w/bad.fdd:1:20: error E101: unexpected '{': expected one of '(', a name
    sphere ball radius {
                       ^
2 errors, 1 warning`;

test("fddc's human diagnostics are read with their 1-based positions", () => {
  const d = parseDiagnostics(STDERR);
  assert.equal(d.length, 2);
  assert.deepEqual(d[1], { file: "/w/bad.fdd", line: 1, column: 20, severity: "error", code: "E101",
    message: "unexpected '{': expected one of '(', a name" });
  assert.equal(failureMessage("Render Frame", STDERR, 1),
    "Render Frame failed: E101 at line 1, column 20: unexpected '{': expected one of '(', a name");
  assert.equal(failureMessage("Render Frame", "fddc render: cannot write x.png\n", 2), "Render Frame failed: fddc render: cannot write x.png");
});

test("argument lists follow README's CLI table", () => {
  assert.deepEqual(renderFrameArgs("a.fdd", 1.5, "/o/t.png", { size: "", spp: 4 }),
    ["render", "a.fdd", "-o", "/o/t.png", "--time", "1.5", "--shading", "phong", "--spp", "4"]);
  assert.deepEqual(renderFilmArgs("a.fdd", 0, 3, 76, "/o", { size: "320x240", spp: 2 }),
    ["render", "a.fdd", "--frames", "0:3:76", "-o", "/o/%04d.png", "--preview", "/o/preview.gif", "--contact-sheet",
      "/o/contact.png", "--no-progress", "--spp", "2", "--size", "320x240"]);
  assert.deepEqual(crosscheckArgs("a.fdd", 0.1 + 0.2, "/o", { size: "", spp: 16 }),
    ["crosscheck", "a.fdd", "--time", "0.3", "--json", "--out", "/o", "--spp", "16"]);
  assert.throws(() => renderFilmArgs("a.fdd", 0, 1, 0, "/o", { size: "", spp: 1 }), /at least one frame/);
});

test("the cross-check's JSON is checked for what the panel shows", () => {
  const ok = { time: 0, psnr: 31.5, mean_abs_error: 0.01, flip: 0.05, variant: "scalar_rgb", threshold_db: 25, passed: true,
    size: [64, 48], spp: 16, notes: [], paths: { engine: "/o/e.png", mitsuba: "/o/m.png", diff: "/o/d.png" } };
  assert.equal(parseCrosscheck(JSON.stringify(ok)).psnr, 31.5);
  assert.throws(() => parseCrosscheck("oops"), /no JSON/);
  assert.throws(() => parseCrosscheck(JSON.stringify({ ...ok, paths: {} })), /--out/);
});
