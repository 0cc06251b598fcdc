import assert from "node:assert/strict";
import { test } from "node:test";
import * as m from "../../src/trackview/model";
import { parseTrackToHost } from "../../src/trackview/messages";
import { scene } from "./scene-fixture";

test("rows follow the CS tree: children under their parent, a surface sub-row where there are surface states", () => {
  const rows = m.rows(scene());
  assert.deepEqual(rows.map((r) => `${r.object}:${r.track}:${r.depth}`),
    ["cam:at:0", "floor:at:0", "ball:at:1", "ball:surface:1", "k1:at:0"]);
  const ball = rows[2];
  assert.deepEqual(ball.bars.map((b) => [b.ta, b.tb, b.movable]), [[0, 0, false], [2, 4, true], [6, 6, true]]);
  assert.equal(ball.bars[1].label, "C1 · wheel");
  assert.equal(rows[0].bars[0].label, "C1 · target ball");
  assert.equal(rows[1].bars[0].label, "C1 · p k1");
  assert.equal(rows[3].bars[0].label, "C0 texture chess");
});

test("the time axis maps both ways and clamps to [0, duration]", () => {
  const a = { duration: 10, width: 516, margin: 8 };
  assert.equal(m.timeToX(a, 0), 8);
  assert.equal(m.timeToX(a, 10), 508);
  assert.equal(m.xToTime(a, 258), 5);
  assert.equal(m.xToTime(a, -50), 0);
  assert.equal(m.xToTime(a, 9999), 10);
});

test("snapping: to another state's time within the tolerance, else to the nearest frame", () => {
  const targets = m.snapTargets(scene(), { object: "ball", track: "at", index: 1 });
  assert.deepEqual(targets, [0, 5, 6]); // ball's [2, 4] is the dragged one; 5 is a cut
  assert.equal(m.snap(5.93, 25, targets, 0.1), 6);
  assert.equal(m.snap(5.29, 25, targets, 0.1), 5.28); // nearest 1/25 s frame
  assert.equal(m.snap(4.96, 25, targets, 0.1), 5);
  assert.throws(() => m.snap(1, 0, [], 0.1), /fps/);
});

test("the overlap check: shared stretch, a key inside a state, the same interval; touching ends are fine", () => {
  const bars = m.rows(scene())[2].bars; // ball: [0,0] [2,4] [6,6]
  assert.equal(m.overlapping(bars, 1, 3, 6.5), 2);
  assert.equal(m.overlapping(bars, 1, 4, 6), null); // ends meet
  assert.equal(m.overlapping(bars, 2, 3, 3), 1); // a key inside [2, 4]
  assert.equal(m.overlapping(bars, 2, 4, 4), null); // on the end
  assert.equal(m.overlapping(bars, 0, 2, 4), 1);
});

test("hit-testing: the ends of a bar resize it, the body moves it, a narrow bar only moves", () => {
  assert.equal(m.barPart(2, 100), "start");
  assert.equal(m.barPart(97, 100), "end");
  assert.equal(m.barPart(50, 100), "body");
  assert.equal(m.barPart(1, 10), "body");
  const row = m.rows(scene())[2];
  assert.equal(m.barAt(row, 3, 0)?.index, 1);
  assert.equal(m.barAt(row, 5, 0), null);
  assert.equal(m.barAt(row, 6.02, 0.05)?.index, 2);
});

test("a drag becomes moveState (body) or resizeState (an end), snapped; no edit when nothing moved", () => {
  const d: m.Drag = { object: "ball", track: "at", index: 1, part: "body", ta: 2, tb: 4 };
  const targets = m.snapTargets(scene(), d);
  const to = m.dragged(d, 0.93, 25, targets, 0.1); // tb would be 4.93: snaps to the cut at 5
  assert.deepEqual(to, { ta: 3, tb: 5 });
  assert.deepEqual(m.dragEdit(d, to), { op: "moveState", object: "ball", track: "at", index: 1, delta: 1 });
  const end = { ...d, part: "end" as const };
  const to2 = m.dragged(end, 1.29, 25, targets, 0.01);
  assert.deepEqual(to2, { ta: 2, tb: 5.28 });
  assert.deepEqual(m.dragEdit(end, to2), { op: "resizeState", object: "ball", track: "at", index: 1, ta: 2, tb: 5.28 });
  assert.equal(m.dragEdit(d, m.dragged(d, 0.001, 25, targets, 0.0)), null);
});

test("the track view's messages are validated (the webview is untrusted)", () => {
  assert.deepEqual(parseTrackToHost({ type: "edit", op: { op: "addState", object: "ball", time: 2 } }),
    { type: "edit", op: { op: "addState", object: "ball", time: 2 } });
  assert.deepEqual(parseTrackToHost({ type: "edit", op: { op: "removeState", object: "ball", index: 1 } }),
    { type: "edit", op: { op: "removeState", object: "ball", track: "at", index: 1 } });
  assert.throws(() => parseTrackToHost({ type: "edit", op: { op: "moveState", object: "ball", index: 1.5, delta: 1 } }), /index/);
  assert.throws(() => parseTrackToHost({ type: "edit", op: { op: "drag", object: "ball", time: 1, delta: [1, 2] } }), /three numbers/);
  assert.throws(() => parseTrackToHost({ type: "edit", op: { op: "format" } }), /unknown op/);
  assert.throws(() => parseTrackToHost({ type: "time", time: NaN }), /not a number/);
  assert.throws(() => parseTrackToHost({ type: "nope" }), /unknown type/);
});
