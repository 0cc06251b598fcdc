// The track view's messages between its webview and the extension host. No VS Code or DOM imports.
import { EditOp, ModelScene, parseEditOp } from "../views/scene";

export type TrackToHost =
  | { type: "ready" }
  | { type: "time"; time: number }
  | { type: "edit"; op: EditOp }
  | { type: "reveal"; object: string; track: "at" | "surface"; index: number }
  | { type: "revealCut"; time: number };

export type TrackToWebview =
  | { type: "scene"; scene: ModelScene }
  | { type: "time"; time: number }
  | { type: "message"; text: string; error: boolean };

/** Validates a message from the track view's webview (untrusted); throws on anything malformed. */
export function parseTrackToHost(raw: unknown): TrackToHost {
  if (typeof raw !== "object" || raw === null) throw new Error("track view message: not an object");
  const m = raw as Record<string, unknown>;
  const num = (v: unknown, what: string): number => {
    if (typeof v !== "number" || !Number.isFinite(v)) throw new Error(`track view message: ${what} is not a number`);
    return v;
  };
  switch (m.type) {
    case "ready": return { type: "ready" };
    case "time": return { type: "time", time: num(m.time, "time") };
    case "edit": return { type: "edit", op: parseEditOp(m.op) };
    case "reveal": {
      if (typeof m.object !== "string" || (m.track !== "at" && m.track !== "surface")) throw new Error("track view message: bad reveal");
      return { type: "reveal", object: m.object, track: m.track, index: num(m.index, "index") };
    }
    case "revealCut": return { type: "revealCut", time: num(m.time, "time") };
    default: throw new Error(`track view message: unknown type ${JSON.stringify(m.type)}`);
  }
}
