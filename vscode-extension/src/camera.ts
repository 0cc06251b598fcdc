// The free view's camera and its mouse navigation, as the thesis's editor does it (§3.1, (3.1)-(3.4),
// Table D.1). Plain math, no VS Code or DOM: the webview and the unit tests both import it.
//
// A camera is a coordinate system C (its CS -> world transform: columns x, y, z and the origin) with
// the eye at (-d, 0, 0)_C looking along +x_C, +z_C up; the view plane is x_C = 0, its visible window
// z in [-1/m, 1/m], y in [-(W/H)/m, (W/H)/m] (fdd_engine/render/camera.py). Camera +y maps to the
// screen's LEFT. The free camera's parent is the world, so "C.parent's z" in (3.3) is the world z.

export type Vec3 = [number, number, number];
/** Row-major 4x4: rows[i][j]; the columns 0..2 are the CS's axes in world coordinates, column 3 its origin. */
export type Mat4 = number[][];

export interface FreeCamera {
  matrix: Mat4;
  distance: number;
  magnification: number;
  /** Distance from the CS origin along +x to the point the view turns about and fits to. */
  focus: number;
}

/** What a projection needs of a camera: its CS -> world matrix, distance and magnification (a scene
 * camera's, as fdd/frames reports it, or the free camera's). */
export type Projection = Pick<FreeCamera, "matrix" | "distance" | "magnification">;

export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a: Vec3, k: number): Vec3 => [a[0] * k, a[1] * k, a[2] * k];
export const dot = (a: Vec3, b: Vec3): number => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a: Vec3, b: Vec3): Vec3 => [
  a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const norm = (a: Vec3): number => Math.hypot(a[0], a[1], a[2]);
export function normalize(a: Vec3): Vec3 {
  const n = norm(a);
  if (!(n > 0)) throw new Error("cannot normalize a zero vector");
  return scale(a, 1 / n);
}

export function axis(m: Mat4, j: 0 | 1 | 2 | 3): Vec3 {
  return [m[0][j], m[1][j], m[2][j]];
}

export function fromAxes(x: Vec3, y: Vec3, z: Vec3, origin: Vec3): Mat4 {
  return [
    [x[0], y[0], z[0], origin[0]],
    [x[1], y[1], z[1], origin[1]],
    [x[2], y[2], z[2], origin[2]],
    [0, 0, 0, 1],
  ];
}

/** Rodrigues: v rotated by `angle` radians about the unit vector `u`. */
export function rotate(v: Vec3, u: Vec3, angle: number): Vec3 {
  const c = Math.cos(angle), s = Math.sin(angle);
  return add(add(scale(v, c), scale(cross(u, v), s)), scale(u, dot(u, v) * (1 - c)));
}

/** A camera at `eye` looking at `target`, +z_C as near world +z as the view direction allows. */
export function lookAt(eye: Vec3, target: Vec3, distance = 2, magnification = 1): FreeCamera {
  const x = normalize(sub(target, eye));
  let y = cross([0, 0, 1], x);
  if (norm(y) < 1e-9) y = [0, 1, 0]; // looking straight up or down
  y = normalize(y);
  const z = cross(x, y);
  // The CS origin sits `distance` in front of the eye (the eye is at (-d, 0, 0)_C).
  const origin = add(eye, scale(x, distance));
  return { matrix: fromAxes(x, y, z, origin), distance, magnification, focus: Math.max(norm(sub(target, origin)), 1e-6) };
}

/** The default free view: from the front-right, above the floor, at the world origin. */
export function defaultFreeCamera(): FreeCamera {
  return lookAt([7, -9, 5], [0, 0, 0.5], 2, 1);
}

function withOrigin(cam: FreeCamera, origin: Vec3): FreeCamera {
  return { ...cam, matrix: fromAxes(axis(cam.matrix, 0), axis(cam.matrix, 1), axis(cam.matrix, 2), origin) };
}

/** World units per pixel at the focus point (so a drag moves the focused content with the mouse). */
export function unitsPerPixel(cam: FreeCamera, height: number): number {
  const pixelsPerUnit = cam.magnification * height / 2;
  return (cam.focus + cam.distance) / (cam.distance * pixelsPerUnit);
}

/** (3.1): translation in the view plane, ΔX along (0,1,0)_C and ΔY along (0,0,1)_C (world units;
 * ΔY grows upward, as the thesis's mouse coordinates from the lower left corner do). */
export function pan(cam: FreeCamera, dX: number, dY: number): FreeCamera {
  const o = axis(cam.matrix, 3);
  return withOrigin(cam, add(o, add(scale(axis(cam.matrix, 1), dX), scale(axis(cam.matrix, 2), dY))));
}

/** (3.2): the dolly, ΔY along the look-at vector (1,0,0)_C; the focus point stays where it is in the world
 * (never behind the camera). */
export function dolly(cam: FreeCamera, dY: number): FreeCamera {
  const step = Math.min(dY, cam.focus * 0.95);
  const moved = withOrigin(cam, add(axis(cam.matrix, 3), scale(axis(cam.matrix, 0), step)));
  return { ...moved, focus: cam.focus - step };
}

function rotateFrame(cam: FreeCamera, u: Vec3, angle: number, pivot: Vec3): FreeCamera {
  const [x, y, z, o] = [0, 1, 2, 3].map((j) => axis(cam.matrix, j as 0 | 1 | 2 | 3));
  const origin = add(pivot, rotate(sub(o, pivot), u, angle));
  return { ...cam, matrix: fromAxes(rotate(x, u, angle), rotate(y, u, angle), rotate(z, u, angle), origin) };
}

/** The focus point in world coordinates: `focus` ahead of the CS origin along +x_C. */
export function focusPoint(cam: FreeCamera): Vec3 {
  return add(axis(cam.matrix, 3), scale(axis(cam.matrix, 0), cam.focus));
}

/** (3.3): turns the look-at vector: a rotation about (0,1,0)_C, then one about the parent's (world) z,
 * both about the focus point, so the up vector stays vertical. `yaw` goes with horizontal mouse motion
 * and `pitch` with vertical motion (radians). */
export function turn(cam: FreeCamera, yaw: number, pitch: number): FreeCamera {
  const pivot = focusPoint(cam);
  const pitched = rotateFrame(cam, axis(cam.matrix, 1), pitch, pivot);
  // Refuse to pitch over the pole: the up vector would turn upside down.
  const up = axis(pitched.matrix, 2);
  const base = up[2] > 1e-3 ? pitched : cam;
  return rotateFrame(base, [0, 0, 1], yaw, pivot);
}

/** (3.4): rolls the camera about the look-at vector (1,0,0)_C; the only move that tilts the up vector. */
export function roll(cam: FreeCamera, angle: number): FreeCamera {
  return rotateFrame(cam, axis(cam.matrix, 0), angle, axis(cam.matrix, 3));
}

/** Pixel position (origin top left) of a world point; null behind the eye. */
export function project(cam: Projection, p: Vec3, width: number, height: number): [number, number] | null {
  const d = sub(p, axis(cam.matrix, 3));
  const q: Vec3 = [dot(d, axis(cam.matrix, 0)), dot(d, axis(cam.matrix, 1)), dot(d, axis(cam.matrix, 2))];
  const w = q[0] + cam.distance;
  if (!(w > 1e-9)) return null;
  const k = cam.distance / w;
  const s = cam.magnification * height / 2;
  return [width / 2 - q[1] * k * s, height / 2 - q[2] * k * s];
}

export interface Box { minX: number; minY: number; maxX: number; maxY: number }

/** Double click: moves the camera so that the drawn content's pixel box `box` (measured in this very
 * camera's view) is centred and fills `fill` of the smaller canvas side. The box's depth is taken to be
 * the focus distance. Returns the camera unchanged for an empty box. */
export function fit(cam: FreeCamera, box: Box, width: number, height: number, fill = 0.8): FreeCamera {
  const bw = box.maxX - box.minX, bh = box.maxY - box.minY;
  if (!(bw >= 0 && bh >= 0) || !Number.isFinite(bw + bh)) return cam;
  const upp = unitsPerPixel(cam, height);
  const cx = (box.minX + box.maxX) / 2 - width / 2;
  const cy = (box.minY + box.maxY) / 2 - height / 2;
  // Screen right is -y_C, screen down is -z_C.
  const centred = pan(cam, -cx * upp, -cy * upp);
  const frac = Math.max(bw / width, bh / height);
  if (!(frac > 1e-6)) return centred;
  const depth = cam.focus + cam.distance; // eye to focus
  const wanted = depth * frac / fill;
  return dolly(centred, depth - Math.max(wanted, cam.distance * 1.05));
}

/** The wire shape `fdd/frames` takes for a free view. */
export function toRequest(cam: FreeCamera): { kind: "free"; matrix: Mat4; distance: number; magnification: number } {
  return { kind: "free", matrix: cam.matrix.map((r) => r.slice()), distance: cam.distance, magnification: cam.magnification };
}

/** Which mouse gesture a set of pressed buttons makes (Table D.1; all three, or Shift with any, rolls). */
export type Gesture = "pan" | "dolly" | "turn" | "roll";
export function gestureFor(buttons: number, shift: boolean, alt = false): Gesture | null {
  // MouseEvent.buttons: 1 left, 2 right, 4 middle.
  if (buttons === 0) return null;
  if (shift || (buttons & 7) === 7) return "roll";
  if (buttons & 4 || alt) return "dolly";
  if (buttons & 2) return "turn";
  if (buttons & 1) return "pan";
  return null;
}

/** Applies one mouse move (browser pixels: dx right, dy down) of a gesture. */
export function navigate(cam: FreeCamera, g: Gesture, dx: number, dy: number, height: number): FreeCamera {
  const upp = unitsPerPixel(cam, height);
  const radPerPixel = Math.PI / height; // half a turn across the canvas height
  switch (g) {
    // (3.1): the drawn scene follows the mouse both ways (the camera moves opposite to the mouse).
    case "pan": return pan(cam, dx * upp, dy * upp);
    case "dolly": return dolly(cam, -dy * upp * 4); // (3.2): moving the mouse up moves forward
    case "turn": return turn(cam, -dx * radPerPixel, -dy * radPerPixel);
    case "roll": return roll(cam, dx * radPerPixel);
  }
}

/** The wheel dollies: one notch (deltaY 100) moves a tenth of the way to the focus point. */
export function wheel(cam: FreeCamera, deltaY: number): FreeCamera {
  return dolly(cam, -(deltaY / 100) * 0.1 * (cam.focus + cam.distance));
}
