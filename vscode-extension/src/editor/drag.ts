// The editor mode's gestures in the preview as plain math (no VS Code, no DOM; unit-tested), for any
// camera: the free view's or a scene camera's, whose projection fdd/frames returns with each frame
// (option "controls"). Pixels are the frame's (origin top left, y down), as fdd/frames draws them.
//
// - translate in the view plane (the thesis's editor, B.3.4): the object's origin follows the mouse;
// - translate along an axis (a handle, or X/Y/Z held): the motion along that axis's picture on screen;
// - rotate about an axis through the object's origin: the angle the mouse sweeps about the origin's
//   picture, counter-clockwise on screen being a right-hand turn about an axis pointing at the viewer.
import { Projection, Vec3, add, axis, dot, normalize, project, scale, sub } from "../camera";

/** An object's coordinate system at a frame's time, in the world (fdd/frames "controls"). */
export interface Controls {
  object: number;
  origin: Vec3;
  /** The object's own x, y, z axes. */
  axes: [Vec3, Vec3, Vec3];
  /** Its parent's axes (the world's for a root object): what the axis gestures follow. */
  parentAxes: [Vec3, Vec3, Vec3];
}

export type Axis = 0 | 1 | 2;
export const AXIS_NAMES = ["x", "y", "z"] as const;
/** Screen length (px) of the handles drawn along the parent's axes of the selected object. */
export const HANDLE_PX = 48;

const round6 = (v: Vec3): Vec3 => v.map((x) => Math.round(x * 1e6) / 1e6 + 0) as Vec3;

/** Distance from the eye along the look-at vector to `p` (the eye is at (−d, 0, 0) of the camera CS). */
function depth(view: Projection, p: Vec3): number {
  return dot(sub(p, axis(view.matrix, 3)), axis(view.matrix, 0)) + view.distance;
}

/** The world vector that moves the point `at` by (dx, dy) pixels on a canvas `height` pixels high,
 * parallel to the view plane: camera +y is the screen's left, +z its top. */
export function viewPlaneDrag(view: Projection, at: Vec3, dx: number, dy: number, height: number): Vec3 {
  if (!(height > 0)) throw new Error(`drag: the canvas height must be > 0, got ${height}`);
  const w = depth(view, at);
  if (!(w > 1e-9)) throw new Error("drag: the object is behind the camera");
  const k = w / (view.distance * view.magnification * height / 2); // world units per pixel at that depth
  return round6(add(scale(axis(view.matrix, 1), -dx * k), scale(axis(view.matrix, 2), -dy * k)));
}

/** Pixels per world unit along `dir` at `at` on screen (the axis's picture, linearised at `at`). */
export function screenAxis(view: Projection, at: Vec3, dir: Vec3, width: number, height: number): [number, number] {
  const p0 = project(view, at, width, height);
  if (!p0) throw new Error("drag: the object is behind the camera");
  const eps = 1e-3 * Math.max(depth(view, at), 1e-3);
  const p1 = project(view, add(at, scale(normalize(dir), eps)), width, height);
  if (!p1) throw new Error("drag: the axis leaves the view");
  return [(p1[0] - p0[0]) / eps, (p1[1] - p0[1]) / eps];
}

/** The world vector along `dir` for a mouse motion (dx, dy): the motion's component along the axis's
 * picture, so the origin's picture follows the mouse as far as the axis allows. */
export function axisDrag(view: Projection, at: Vec3, dir: Vec3, dx: number, dy: number, width: number,
  height: number): Vec3 {
  const s = screenAxis(view, at, dir, width, height);
  const s2 = s[0] * s[0] + s[1] * s[1];
  // An axis seen end on (under a pixel per 1000 units of motion) cannot be dragged along.
  if (!(s2 > 1e-6 * (height * height))) throw new Error("drag: that axis points at the camera; drag along another one");
  // The axis's picture is a straight line (perspective keeps lines straight): the origin goes to the foot
  // of the mouse on it, found by a few Newton steps along the axis (the picture's scale varies with depth).
  const u = normalize(dir), n = Math.sqrt(s2), sn: [number, number] = [s[0] / n, s[1] / n];
  const p0 = project(view, at, width, height)!;
  const target = dx * sn[0] + dy * sn[1];
  let lambda = target / n;
  for (let i = 0; i < 6; i++) {
    const q = add(at, scale(u, lambda));
    const p = project(view, q, width, height);
    if (!p) throw new Error("drag: that would move the object behind the camera");
    const got = (p[0] - p0[0]) * sn[0] + (p[1] - p0[1]) * sn[1];
    const sl = screenAxis(view, q, u, width, height);
    const rate = sl[0] * sn[0] + sl[1] * sn[1];
    if (!(Math.abs(rate) > 1e-9)) break;
    lambda += (target - got) / rate;
  }
  return round6(scale(u, lambda));
}

/** Degrees to turn about `dir` through `at` for a mouse motion from `from` to `to` (pixels): the angle
 * swept about the origin's picture. Where the axis lies nearly in the view plane the sweep is
 * ill-defined; there horizontal motion turns it, half a turn across the canvas height. */
export function rotationDegrees(view: Projection, at: Vec3, dir: Vec3, from: [number, number], to: [number, number],
  width: number, height: number): number {
  const c = project(view, at, width, height);
  if (!c) throw new Error("rotate: the object is behind the camera");
  const eye = sub(axis(view.matrix, 3), scale(axis(view.matrix, 0), view.distance));
  const toEye = normalize(sub(eye, at));
  const facing = dot(normalize(dir), toEye); // > 0: the axis points at the viewer
  let deg: number;
  if (Math.abs(facing) < 0.15) {
    deg = (to[0] - from[0]) / height * 180 * (facing < 0 ? -1 : 1);
  } else {
    const a0 = Math.atan2(from[1] - c[1], from[0] - c[0]);
    const a1 = Math.atan2(to[1] - c[1], to[0] - c[0]);
    let sweep = a1 - a0; // y down: positive is clockwise on screen
    while (sweep > Math.PI) sweep -= 2 * Math.PI;
    while (sweep <= -Math.PI) sweep += 2 * Math.PI;
    deg = (facing > 0 ? -sweep : sweep) * 180 / Math.PI;
  }
  return Math.round(deg * 1e4) / 1e4 + 0;
}

/** Which handle of the selected object's controls is under (x, y): "origin", an axis (its tip along the
 * parent's axis, HANDLE_PX away on screen), or null; within `radius` pixels. */
export function handleAt(view: Projection, c: Controls, x: number, y: number, width: number, height: number,
  radius = 7): "origin" | Axis | null {
  const tips = handleTips(view, c, width, height);
  if (!tips) return null;
  let best: "origin" | Axis | null = null;
  let bestD = radius;
  const consider = (p: [number, number] | null, h: "origin" | Axis) => {
    if (!p) return;
    const d = Math.hypot(p[0] - x, p[1] - y);
    if (d <= bestD) { best = h; bestD = d; }
  };
  tips.tips.forEach((p, i) => consider(p, i as Axis));
  consider(tips.origin, "origin");
  return best;
}

/** Where the selected object's handles are drawn: its origin and, HANDLE_PX away on screen, the tip of
 * each parent axis (null for an axis seen end on); null when the origin is behind the camera. */
export function handleTips(view: Projection, c: Controls, width: number, height: number):
  { origin: [number, number]; tips: ([number, number] | null)[] } | null {
  const o = project(view, c.origin, width, height);
  if (!o) return null;
  const tips = c.parentAxes.map((a) => {
    let s: [number, number];
    try { s = screenAxis(view, c.origin, a, width, height); } catch { return null; }
    const n = Math.hypot(s[0], s[1]);
    if (!(n > 1e-9)) return null;
    // HANDLE_PX on screen: the linear guess, corrected a few times for the perspective.
    let along = HANDLE_PX / n;
    let p: [number, number] | null = null;
    for (let i = 0; i < 4; i++) {
      p = project(view, add(c.origin, scale(normalize(a), along)), width, height);
      const got = p ? Math.hypot(p[0] - o[0], p[1] - o[1]) : 0;
      if (!p || !(got > 1e-9)) return null;
      along *= HANDLE_PX / got;
    }
    // Seen nearly end on, the handle would sit on the origin: leave it out.
    return p && Math.hypot(p[0] - o[0], p[1] - o[1]) > HANDLE_PX / 4 ? p : null;
  });
  return { origin: o, tips };
}
