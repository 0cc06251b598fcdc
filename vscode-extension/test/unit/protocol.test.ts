import assert from "node:assert/strict";
import { test } from "node:test";
import { nearestFrame, parseToHost, rangeContains, runCount } from "../../src/preview/protocol";

test("runCount: 30 frames per second of scene, ends included, capped", () => {
  assert.equal(runCount(4, 301), 121);
  assert.equal(runCount(20, 301), 301);
  assert.equal(runCount(0, 301), 1);
  assert.equal(runCount(0.01, 301), 2);
});

test("nearestFrame maps a time to the nearest of an evenly spaced run", () => {
  assert.equal(nearestFrame(0, 4, 121, 0), 0);
  assert.equal(nearestFrame(0, 4, 121, 4), 120);
  assert.equal(nearestFrame(0, 4, 121, 2.01), 60);
  assert.equal(nearestFrame(0, 4, 121, 9), 120);
  assert.equal(nearestFrame(2, 2, 1, 3), 0);
});

test("rangeContains is end-exclusive", () => {
  const r = { start: { line: 1, character: 2 }, end: { line: 3, character: 0 } };
  assert.ok(rangeContains(r, { line: 1, character: 2 }));
  assert.ok(rangeContains(r, { line: 2, character: 99 }));
  assert.ok(!rangeContains(r, { line: 3, character: 0 }));
  assert.ok(!rangeContains(r, { line: 1, character: 1 }));
});

test("parseToHost keeps the options it knows and rejects wrong types", () => {
  const m = parseToHost({ type: "view", seq: 2, view: { purpose: "run", start: 0, end: 1, count: 2, width: 10.4, height: 20,
    camera: { kind: "named", name: "cam" }, options: { grid: false } } });
  assert.deepEqual(m, { type: "view", seq: 2, view: { purpose: "run", start: 0, end: 1, count: 2, width: 10, height: 20,
    camera: { kind: "named", name: "cam" }, options: { grid: false, keys: true, axes: false, traces: false, bounds: false },
    focus: null } });
  const f = parseToHost({ type: "view", seq: 3, view: { purpose: "single", start: 1, end: 1, count: 1, width: 10, height: 20,
    camera: { kind: "active" }, options: {}, focus: "ball" } });
  assert.equal(f.type === "view" && f.view.focus, "ball");
  assert.throws(() => parseToHost({ type: "view", seq: 2, view: { purpose: "run", start: 0, end: 1, count: 2, width: 10,
    height: 20, camera: { kind: "active" }, options: {}, focus: 3 } }), /focus is not/);
  assert.throws(() => parseToHost({ type: "view", seq: 2, view: { purpose: "run", start: 0, end: 1, count: 2, width: 10,
    height: 20, camera: { kind: "active" }, options: { grid: "yes" } } }), /grid is not a boolean/);
});
