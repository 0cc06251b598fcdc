// The editor mode's host side: a gesture on an object in the preview (webview/main.ts, its math in
// editor/drag.ts) arrives as an `editObject` message and becomes one fdd/edit at the preview's time:
// `drag` by a world vector (the server moves the state that holds t, or adds a key at t: AddAT) or
// `rotate` about a world axis through the object's origin.
import type { SceneResult } from "../preview/protocol";
import type { Vec3 } from "../camera";

export type GestureRequest =
  | { op: "drag"; object: string; time: number; delta: Vec3 }
  | { op: "rotate"; object: string; time: number; axis: Vec3; degrees: number };

/** Checks the webview's editObject message (untrusted) and turns it into fdd/edit's params; throws
 * with a message a person can read when it cannot be done. */
export function gestureRequest(raw: unknown, scene: SceneResult | null): GestureRequest {
  const m = (raw ?? {}) as Record<string, unknown>;
  const num = (v: unknown, what: string): number => {
    if (typeof v !== "number" || !Number.isFinite(v)) throw new Error(`${String(m.op)}: ${what} is not a number`);
    return v;
  };
  const vec = (v: unknown, what: string): Vec3 => {
    if (!Array.isArray(v) || v.length !== 3) throw new Error(`${String(m.op)}: ${what} is not a vector of 3 numbers`);
    return v.map((x) => num(x, what)) as Vec3;
  };
  if (m.op !== "drag" && m.op !== "rotate") throw new Error(`editObject: unknown op ${JSON.stringify(m.op)}`);
  const id = num(m.object, "object"), time = num(m.time, "time");
  if (!scene) throw new Error(`${m.op}: the preview has no scene yet`);
  const o = scene.objects.find((x) => x.id === id);
  if (!o) throw new Error(`${m.op}: no object with id ${id} in the current scene`);
  if (m.op === "drag") return { op: "drag", object: o.name, time, delta: vec(m.delta, "delta") };
  return { op: "rotate", object: o.name, time, axis: vec(m.axis, "axis"), degrees: num(m.degrees, "degrees") };
}
