// The editor mode's host side: a Ctrl+drag of an object in the preview (webview/main.ts) becomes one
// fdd/edit `drag` at the preview's time, by the world vector dragVector() gives for the free view's
// camera. The server moves the state that holds t, or adds a key at t (AddAT) when none does.
import type { FreeCamera } from "../camera";
import type { SceneResult } from "../preview/protocol";
import { dragVector } from "./drag";

export interface DragRequest { object: string; time: number; delta: [number, number, number] }

/** Checks the webview's dragObject message (untrusted) and turns it into fdd/edit's drag params;
 * throws with a message a person can read when it cannot be done. */
export function dragRequest(raw: unknown, scene: SceneResult | null): DragRequest {
  const m = (raw ?? {}) as Record<string, unknown>;
  for (const k of ["object", "time", "dx", "dy", "height"]) {
    if (typeof m[k] !== "number" || !Number.isFinite(m[k] as number)) throw new Error(`drag: ${k} is not a number`);
  }
  if (!scene) throw new Error("drag: the preview has no scene yet");
  const o = scene.objects.find((x) => x.id === m.object);
  if (!o) throw new Error(`drag: no object with id ${String(m.object)} in the current scene`);
  const cam = m.camera as FreeCamera | null;
  if (!cam || !Array.isArray(cam.matrix) || !(cam.distance > 0) || !(cam.magnification > 0) || !(cam.focus > 0)) {
    throw new Error("drag: switch the preview to the free view to drag objects (the editor maps the motion through its camera)");
  }
  return { object: o.name, time: m.time as number, delta: dragVector(cam, m.dx as number, m.dy as number, m.height as number) };
}
