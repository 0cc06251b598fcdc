// The editor mode's drag in the preview: a mouse motion of (dx, dy) pixels over an object becomes the
// world vector fdd/edit's `drag` moves it by, in the view plane of the free camera (the plane through
// the focus point, parallel to the image; the thesis's editor translates in the view plane, B.3.4).
// Plain math over camera.ts, unit-tested.
import { FreeCamera, Vec3, add, axis, scale, unitsPerPixel } from "../camera";

/** The world vector under a drag of (dx, dy) pixels (origin top left, y down) on a canvas `height`
 * pixels high: camera +y is the screen's left, +z its top, so right is −y_C and down is −z_C. A point
 * at the focus depth moves exactly with the mouse. */
export function dragVector(cam: FreeCamera, dx: number, dy: number, height: number): Vec3 {
  if (!(height > 0)) throw new Error(`drag: the canvas height must be > 0, got ${height}`);
  const k = unitsPerPixel(cam, height);
  const v = add(scale(axis(cam.matrix, 1), -dx * k), scale(axis(cam.matrix, 2), -dy * k));
  return v.map((x) => Math.round(x * 1e6) / 1e6) as Vec3;
}
