import assert from "node:assert/strict";
import { test } from "node:test";
import * as c from "../../src/camera";

const W = 640, H = 480;
const close = (a: number, b: number, eps = 1e-6) => assert.ok(Math.abs(a - b) <= eps, `${a} != ${b} (±${eps})`);
const closeV = (a: number[], b: number[], eps = 1e-6) => a.forEach((x, i) => close(x, b[i], eps));

function orthonormal(m: c.Mat4): void {
  const x = c.axis(m, 0), y = c.axis(m, 1), z = c.axis(m, 2);
  close(c.norm(x), 1); close(c.norm(y), 1); close(c.norm(z), 1);
  close(c.dot(x, y), 0); close(c.dot(y, z), 0); close(c.dot(x, z), 0);
  closeV(c.cross(x, y), z); // right-handed: x forward, y left, z up
}

test("lookAt puts the target on the screen centre with z up", () => {
  const cam = c.lookAt([5, -5, 3], [0, 0, 1]);
  orthonormal(cam.matrix);
  const p = c.project(cam, [0, 0, 1], W, H)!;
  closeV(p, [W / 2, H / 2]);
  assert.ok(c.axis(cam.matrix, 2)[2] > 0.9, "up vector nearly vertical");
  // Camera +y is the screen's left: a point to the camera's left projects left of centre.
  const left = c.add([0, 0, 1], c.axis(cam.matrix, 1));
  assert.ok(c.project(cam, left, W, H)![0] < W / 2);
});

test("project follows the engine's model: the view plane at x_C = 0 has scale m*H/2 px per unit", () => {
  const cam = c.lookAt([-3, 0, 0], [0, 0, 0], 3, 2); // CS origin at the world origin, eye at (-3, 0, 0)
  closeV(c.axis(cam.matrix, 3), [0, 0, 0]);
  const p = c.project(cam, [0, 0, 0.5], W, H)!; // on the view plane, 0.5 up
  closeV(p, [W / 2, H / 2 - 0.5 * 2 * H / 2]);
  assert.equal(c.project(cam, [-4, 0, 0], W, H), null, "behind the eye");
});

test("(3.1) pan moves parallel to the view plane and the focused content follows the mouse", () => {
  const cam = c.lookAt([6, -6, 4], [0, 0, 0]);
  const before = c.project(cam, c.focusPoint(cam), W, H)!;
  const moved = c.navigate(cam, "pan", 40, -25, H);
  orthonormal(moved.matrix);
  // The look direction is unchanged and the motion has no component along it.
  closeV(c.axis(moved.matrix, 0), c.axis(cam.matrix, 0));
  const delta = c.sub(c.axis(moved.matrix, 3), c.axis(cam.matrix, 3));
  close(c.dot(delta, c.axis(cam.matrix, 0)), 0);
  const after = c.project(moved, c.focusPoint(cam), W, H)!; // the old focus point, seen from the moved camera
  closeV([after[0] - before[0], after[1] - before[1]], [40, -25], 1e-6);
});

test("(3.2) dolly moves along the look-at vector and never past the focus point", () => {
  const cam = c.lookAt([0, -10, 0], [0, 0, 0]);
  const d = c.dolly(cam, 3);
  closeV(c.sub(c.axis(d.matrix, 3), c.axis(cam.matrix, 3)), c.scale(c.axis(cam.matrix, 0), 3));
  closeV(c.focusPoint(d), c.focusPoint(cam));
  const far = c.dolly(cam, 1000);
  assert.ok(far.focus > 0, "still in front of the focus point");
  const w = c.wheel(cam, -100);
  assert.ok(w.focus < cam.focus, "wheel up moves forward");
});

test("(3.3) turn keeps the up vector vertical and the focus point on screen", () => {
  let cam = c.lookAt([6, -6, 4], [0, 0, 0]);
  const f = c.focusPoint(cam);
  for (let i = 0; i < 20; i++) cam = c.navigate(cam, "turn", 13, 7, H);
  orthonormal(cam.matrix);
  close(c.axis(cam.matrix, 1)[2], 0, 1e-9); // y_C stays horizontal: no roll crept in
  assert.ok(c.axis(cam.matrix, 2)[2] > 0, "not upside down");
  closeV(c.project(cam, f, W, H)!, [W / 2, H / 2], 1e-6);
  // Yaw alone turns about the world z: the camera's height does not change.
  const yawed = c.turn(c.lookAt([6, -6, 4], [0, 0, 0]), 0.7, 0);
  close(c.axis(yawed.matrix, 3)[2], c.axis(c.lookAt([6, -6, 4], [0, 0, 0]).matrix, 3)[2]);
});

test("(3.4) roll tilts the up vector about the look-at vector only", () => {
  const cam = c.lookAt([6, -6, 4], [0, 0, 0]);
  const r = c.roll(cam, Math.PI / 2);
  orthonormal(r.matrix);
  closeV(c.axis(r.matrix, 0), c.axis(cam.matrix, 0));
  closeV(c.axis(r.matrix, 3), c.axis(cam.matrix, 3));
  closeV(c.axis(r.matrix, 2), c.scale(c.axis(cam.matrix, 1), -1)); // z_C turned onto -y_C
});

test("Table D.1: left pans, middle dollies, right turns, all three or shift rolls", () => {
  assert.equal(c.gestureFor(1, false), "pan");
  assert.equal(c.gestureFor(4, false), "dolly");
  assert.equal(c.gestureFor(2, false), "turn");
  assert.equal(c.gestureFor(7, false), "roll");
  assert.equal(c.gestureFor(1, true), "roll");
  assert.equal(c.gestureFor(1, false, true), "dolly");
  assert.equal(c.gestureFor(0, false), null);
});

test("fit centres the drawn box and makes it fill the view", () => {
  const cam = c.lookAt([8, -3, 2], [0, 0, 0]);
  // Points on the plane through the focus point, parallel to the view plane: off centre and small.
  const f = c.focusPoint(cam), y = c.axis(cam.matrix, 1), z = c.axis(cam.matrix, 2);
  const corners = [[1.2, 0.4], [4.2, 0.4], [1.2, 2.4], [4.2, 2.4]].map(([a, b]) => c.add(f, c.add(c.scale(y, a), c.scale(z, b))));
  const box = (k: c.FreeCamera): c.Box => {
    const ps = corners.map((p) => c.project(k, p, W, H)!);
    return { minX: Math.min(...ps.map((p) => p[0])), maxX: Math.max(...ps.map((p) => p[0])),
      minY: Math.min(...ps.map((p) => p[1])), maxY: Math.max(...ps.map((p) => p[1])) };
  };
  const fitted = c.fit(cam, box(cam), W, H, 0.8);
  const b = box(fitted);
  close((b.minX + b.maxX) / 2, W / 2, 1e-6);
  close((b.minY + b.maxY) / 2, H / 2, 1e-6);
  close(Math.max((b.maxX - b.minX) / W, (b.maxY - b.minY) / H), 0.8, 1e-6);
  closeV(c.axis(fitted.matrix, 0), c.axis(cam.matrix, 0)); // fitting never turns the camera
});

test("toRequest gives the fdd/frames free camera shape (a copy)", () => {
  const cam = c.defaultFreeCamera();
  const r = c.toRequest(cam);
  assert.equal(r.kind, "free");
  assert.equal(r.matrix.length, 4);
  assert.deepEqual(r.matrix[3], [0, 0, 0, 1]);
  r.matrix[0][0] = 99;
  assert.notEqual(cam.matrix[0][0], 99);
});
