import assert from "node:assert/strict";
import { test } from "node:test";
import { contentBox, pick } from "../../src/preview/geometry";
import type { Frame } from "../../src/preview/protocol";

const frame: Frame = { time: 0, camera: "cam", lines: [
  { object: -1, points: [0, 100, 640, 100] },          // grid
  { object: 0, points: [100, 50, 200, 50, 200, 80] },  // an L
  { object: 3, points: [300, 300, 300, 400] },
] };

test("pick finds the object whose line passes nearest, never the grid", () => {
  assert.equal(pick(frame, 150, 52), 0);
  assert.equal(pick(frame, 203, 70), 0);
  assert.equal(pick(frame, 298, 350), 3);
  assert.equal(pick(frame, 320, 100), null, "on the grid only");
  assert.equal(pick(frame, 500, 500), null);
});

test("contentBox spans the objects' lines, not the grid", () => {
  assert.deepEqual(contentBox(frame), { minX: 100, minY: 50, maxX: 300, maxY: 400 });
  assert.equal(contentBox({ time: 0, camera: null, lines: [{ object: -1, points: [0, 0, 1, 1] }] }), null);
});
