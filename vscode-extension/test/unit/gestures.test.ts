// The editor mode's gesture math (src/editor/drag.ts) and the host's check of the webview's gesture
// message (src/editor/preview.ts), for the free camera and for a scene camera's projection.
import assert from "node:assert/strict";
import { test } from "node:test";
import * as cam from "../../src/camera";
import { Controls, axisDrag, handleAt, handleTips, rotationDegrees, viewPlaneDrag } from "../../src/editor/drag";
import { gestureRequest } from "../../src/editor/preview";
import { scene } from "./scene-fixture";

const W = 640, H = 480;
// A scene camera as fdd/frames reports it (no focus: only matrix, distance, magnification), seen from
// the side and above, zoomed; and the free view's default camera.
const sceneCam: cam.Projection = (({ matrix, distance, magnification }) => ({ matrix, distance, magnification: magnification * 1.7 }))(
  cam.lookAt([3, -8, 4], [0.5, 0, 1], 1.3));
const views: [string, cam.Projection][] = [["scene camera", sceneCam], ["free view", cam.defaultFreeCamera()]];
const P: cam.Vec3 = [1.2, 0.4, 0.8]; // an object's origin, not at either camera's focus

const close = (a: number, b: number, tol: number, what: string) => assert.ok(Math.abs(a - b) < tol, `${what}: ${a} vs ${b}`);

for (const [label, view] of views) {
  test(`${label}: a view-plane drag moves the object's origin with the mouse, in the view plane`, () => {
    const v = viewPlaneDrag(view, P, 40, -25, H);
    close(cam.dot(v, cam.axis(view.matrix, 0)), 0, 1e-6, "along the view direction");
    const a = cam.project(view, P, W, H)!, b = cam.project(view, cam.add(P, v), W, H)!;
    close(b[0] - a[0], 40, 0.01, "dx");
    close(b[1] - a[1], -25, 0.01, "dy");
  });

  test(`${label}: an axis drag stays on the axis and follows the mouse's motion along its picture`, () => {
    for (const dir of [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.6, 0.8, 0]] as cam.Vec3[]) {
      const v = axisDrag(view, P, dir, 30, 12, W, H);
      close(cam.norm(cam.sub(v, cam.scale(cam.normalize(dir), cam.dot(v, cam.normalize(dir))))), 0, 1e-6, "off the axis");
      const a = cam.project(view, P, W, H)!, b = cam.project(view, cam.add(P, v), W, H)!;
      const moved: [number, number] = [b[0] - a[0], b[1] - a[1]];
      // what is left of the mouse motion is across the axis's picture (a small motion: nearly linear)
      const rest = [30 - moved[0], 12 - moved[1]];
      const n = Math.hypot(moved[0], moved[1]);
      if (n > 1e-6) close((rest[0] * moved[0] + rest[1] * moved[1]) / n, 0, 0.01, `left along ${dir}`);
    }
  });

  test(`${label}: a rotation turns a point near the origin the way the mouse sweeps`, () => {
    for (const dir of [[0, 0, 1], [0, 0, -1], [1, 0, 0], cam.axis(view.matrix, 0)] as cam.Vec3[]) {
      const c = cam.project(view, P, W, H)!;
      const from: [number, number] = [c[0] + 60, c[1]], to: [number, number] = [c[0], c[1] - 60]; // a quarter, counter-clockwise
      const deg = rotationDegrees(view, P, dir, from, to, W, H);
      assert.ok(Math.abs(deg) > 1, `turns about ${dir}: ${deg}`);
      // a point off the axis, turned by deg about dir through P (Rodrigues), sweeps counter-clockwise
      const u = cam.normalize(dir);
      const off = cam.normalize(cam.sub(cam.axis(view.matrix, 1), cam.scale(u, cam.dot(cam.axis(view.matrix, 1), u))));
      const q0 = cam.add(P, cam.scale(off, 0.3));
      const q1 = cam.add(P, cam.rotate(cam.scale(off, 0.3), u, deg * Math.PI / 180 * 0.1)); // a tenth: no wrap
      const a0 = cam.project(view, q0, W, H)!, a1 = cam.project(view, q1, W, H)!;
      const cross = (a0[0] - c[0]) * (a1[1] - c[1]) - (a0[1] - c[1]) * (a1[0] - c[0]); // y down: < 0 is counter-clockwise
      const facing = cam.dot(u, cam.normalize(cam.sub(cam.sub(cam.axis(view.matrix, 3), cam.scale(cam.axis(view.matrix, 0), view.distance)), P)));
      if (Math.abs(facing) >= 0.15) assert.ok(cross < 0, `about ${dir}: the point turns counter-clockwise (${cross})`);
    }
    // seen straight down the axis a quarter sweep is a quarter turn
    const down: cam.Projection = cam.lookAt([0, 0, 10], [0, 0, 0], 2);
    const c = cam.project(down, [0, 0, 0], W, H)!;
    close(Math.abs(rotationDegrees(down, [0, 0, 0], [0, 0, 1], [c[0] + 50, c[1]], [c[0], c[1] - 50], W, H)), 90, 1e-6, "quarter");
  });
}

test("the selected object's handles: its origin and the tips of its parent's axes, hit within a few pixels", () => {
  const c: Controls = { object: 1, origin: P, axes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], parentAxes: [[0, 1, 0], [-1, 0, 0], [0, 0, 1]] };
  const t = handleTips(sceneCam, c, W, H)!;
  assert.equal(t.tips.length, 3);
  for (const [i, p] of t.tips.entries()) {
    assert.ok(p, `tip ${i} drawn`);
    close(Math.hypot(p[0] - t.origin[0], p[1] - t.origin[1]), 48, 2, `tip ${i} 48 px out`);
    assert.equal(handleAt(sceneCam, c, p[0] + 3, p[1] - 2, W, H), i);
  }
  assert.equal(handleAt(sceneCam, c, t.origin[0] + 1, t.origin[1], W, H), "origin");
  assert.equal(handleAt(sceneCam, c, t.origin[0] + 25, t.origin[1] + 25, W, H), null);
  // an axis seen end on has no handle and cannot be dragged along
  const down: cam.Projection = cam.lookAt([0, 0, 10], [0, 0, 0], 2);
  const flat: Controls = { ...c, origin: [0, 0, 0], parentAxes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]] };
  assert.equal(handleTips(down, flat, W, H)!.tips[2], null);
  assert.throws(() => axisDrag(down, [0, 0, 0], [0, 0, 1], 10, 10, W, H), /points at the camera/);
  assert.throws(() => viewPlaneDrag(down, [0, 0, 20], 1, 1, H), /behind the camera/);
  assert.throws(() => viewPlaneDrag(down, [0, 0, 0], 1, 1, 0), /height/);
});

test("gestureRequest names the object and checks every number", () => {
  const s = scene() as unknown as Parameters<typeof gestureRequest>[1];
  assert.deepEqual(gestureRequest({ op: "drag", object: 1, time: 2.5, delta: [0.5, 0, -1] }, s),
    { op: "drag", object: "ball", time: 2.5, delta: [0.5, 0, -1] });
  assert.deepEqual(gestureRequest({ op: "rotate", object: 0, time: 1, axis: [0, 0, 1], degrees: -30 }, s),
    { op: "rotate", object: "cam", time: 1, axis: [0, 0, 1], degrees: -30 });
  assert.throws(() => gestureRequest({ op: "drag", object: 9, time: 2, delta: [0, 0, 0] }, s), /no object/);
  assert.throws(() => gestureRequest({ op: "drag", object: 1, time: "x", delta: [0, 0, 0] }, s), /time/);
  assert.throws(() => gestureRequest({ op: "drag", object: 1, time: 1, delta: [0, 0] }, s), /vector/);
  assert.throws(() => gestureRequest({ op: "rotate", object: 1, time: 1, axis: [0, 0, 1], degrees: NaN }, s), /degrees/);
  assert.throws(() => gestureRequest({ op: "scale", object: 1, time: 1 }, s), /unknown op/);
  assert.throws(() => gestureRequest({ op: "drag", object: 1, time: 1, delta: [0, 0, 1] }, null), /no scene/);
});
