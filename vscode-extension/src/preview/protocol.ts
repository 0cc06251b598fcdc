// The messages between the preview webview and the extension host, and the shapes of the server's
// custom requests (docs/lsp.md) the preview reads. No VS Code or DOM imports: unit-tested as is.

export interface LspPosition { line: number; character: number }
export interface LspRange { start: LspPosition; end: LspPosition }

export interface SceneObject {
  id: number; name: string; kind: string; parent: string | null;
  range: LspRange; nameRange: LspRange; autoNamed: boolean;
  track?: unknown[]; surface?: unknown[];
}
export interface SceneResult {
  version: number; duration: number; fps: number; size: [number, number];
  errors: number; warnings: number;
  objects: SceneObject[];
  tree?: unknown[];
  cameras: string[];
  cuts: { time: number; camera: string; range?: LspRange }[];
  ambient?: number[]; defaultCamera?: boolean;
}

export type CameraSpec =
  | { kind: "active" }
  | { kind: "named"; name: string }
  | { kind: "free"; matrix: number[][]; distance: number; magnification: number };

export interface ViewOptions { grid: boolean; keys: boolean; axes: boolean; traces: boolean; bounds: boolean }
export const DEFAULT_OPTIONS: ViewOptions = { grid: true, keys: true, axes: false, traces: false, bounds: false };

export interface FramesParams {
  textDocument: { uri: string };
  start: number; end: number; count: number;
  width: number; height: number;
  camera: CameraSpec;
  /** The toggles, and always "controls": each frame's projection and the objects' CS (editor mode). */
  options: ViewOptions & { controls: boolean };
  /** The object whose CS the floor grid is drawn in (Focus), or null for the world's. */
  focus: string | null;
}
export interface FrameLines { object: number; points: number[]; role?: string }
export interface Frame {
  time: number; camera: string | null; lines: FrameLines[];
  /** With option "controls": the projection the lines were drawn with, and the objects' CS. */
  view?: import("../camera").Projection;
  controls?: import("../editor/drag").Controls[];
}
export interface FramesResult {
  version: number; width: number; height: number;
  objects: { id: number; name: string; kind: string }[];
  frames: Frame[];
}

/** What the webview asks for: one run of frames for its canvas and camera ("run": the whole timeline,
 * "single": only the frame at one time, while the free camera is being dragged). */
export interface ViewRequest {
  purpose: "run" | "single";
  start: number; end: number; count: number;
  width: number; height: number;
  camera: CameraSpec; options: ViewOptions;
  focus: string | null;
}

export type ToHost =
  | { type: "ready" }
  | { type: "view"; seq: number; view: ViewRequest }
  | { type: "select"; object: number }
  | { type: "time"; time: number; playing: boolean }
  /** Editor mode: a gesture on an object (handled by editor/preview.ts, not the controller). */
  | { type: "editObject"; op: "drag"; object: number; time: number; delta: import("../camera").Vec3 }
  | { type: "editObject"; op: "rotate"; object: number; time: number; axis: import("../camera").Vec3; degrees: number };

export type ToWebview =
  | { type: "document"; uri: string; fileName: string }
  | { type: "scene"; scene: SceneResult }
  | { type: "frames"; seq: number; purpose: "run" | "single"; result: FramesResult; errors: number }
  | { type: "status"; errors: number; warnings: number; stale: boolean; message: string | null }
  | { type: "highlight"; object: number | null }
  /** The shared time moved elsewhere (the track view, the director): show it. */
  | { type: "setTime"; time: number }
  /** FDD: Focus / Unfocus: draw the floor grid in this object's CS (null: the world's). */
  | { type: "focus"; object: string | null };

/** The state the webview keeps with getState/setState and the serializer restores. */
export interface PreviewState {
  uri: string;
  time: number; playing: boolean; loop: boolean; speed: number;
  camera: "active" | "free" | { named: string };
  free: import("../camera").FreeCamera | null;
  options: ViewOptions;
  focus: string | null;
}

/** Validates a message from the webview (it is untrusted input); throws on anything malformed. */
export function parseToHost(raw: unknown): ToHost {
  if (typeof raw !== "object" || raw === null) throw new Error("preview message: not an object");
  const m = raw as Record<string, unknown>;
  const num = (v: unknown, what: string): number => {
    if (typeof v !== "number" || !Number.isFinite(v)) throw new Error(`preview message: ${what} is not a number`);
    return v;
  };
  switch (m.type) {
    case "ready": return { type: "ready" };
    case "select": return { type: "select", object: num(m.object, "object") };
    case "time": return { type: "time", time: num(m.time, "time"), playing: m.playing === true };
    case "view": {
      const v = m.view as Record<string, unknown> | undefined;
      if (!v || (v.purpose !== "run" && v.purpose !== "single")) throw new Error("preview message: bad view");
      const count = num(v.count, "count");
      if (count < 1 || !Number.isInteger(count)) throw new Error("preview message: count must be a whole number >= 1");
      const width = num(v.width, "width"), height = num(v.height, "height");
      if (width < 1 || height < 1) throw new Error("preview message: empty canvas");
      return {
        type: "view", seq: num(m.seq, "seq"),
        view: { purpose: v.purpose, start: num(v.start, "start"), end: num(v.end, "end"), count,
          width: Math.round(width), height: Math.round(height),
          camera: parseCamera(v.camera), options: parseOptions(v.options), focus: parseFocus(v.focus) },
      };
    }
    default: throw new Error(`preview message: unknown type ${JSON.stringify(m.type)}`);
  }
}

function parseCamera(raw: unknown): CameraSpec {
  const c = raw as Record<string, unknown> | undefined;
  if (!c) throw new Error("preview message: no camera");
  if (c.kind === "active") return { kind: "active" };
  if (c.kind === "named" && typeof c.name === "string") return { kind: "named", name: c.name };
  if (c.kind === "free") {
    const m = c.matrix;
    if (!Array.isArray(m) || m.length !== 4 || !m.every((r) => Array.isArray(r) && r.length === 4
      && r.every((x) => typeof x === "number" && Number.isFinite(x)))) {
      throw new Error("preview message: the free camera's matrix is not 4x4 numbers");
    }
    const d = c.distance, g = c.magnification;
    if (typeof d !== "number" || !(d > 0) || typeof g !== "number" || !(g > 0)) {
      throw new Error("preview message: the free camera needs distance and magnification > 0");
    }
    return { kind: "free", matrix: m as number[][], distance: d, magnification: g };
  }
  throw new Error("preview message: unknown camera");
}

function parseFocus(raw: unknown): string | null {
  if (raw === undefined || raw === null) return null;
  if (typeof raw !== "string" || raw === "") throw new Error("preview message: focus is not an object's name");
  return raw;
}

function parseOptions(raw: unknown): ViewOptions {
  const o = (raw ?? {}) as Record<string, unknown>;
  const out = { ...DEFAULT_OPTIONS };
  for (const k of Object.keys(DEFAULT_OPTIONS) as (keyof ViewOptions)[]) {
    if (k in o) {
      if (typeof o[k] !== "boolean") throw new Error(`preview message: option ${k} is not a boolean`);
      out[k] = o[k] as boolean;
    }
  }
  return out;
}

/** How many frames a timeline run fetches: 30 per second of scene (the playback rate), both ends
 * included, at most `cap`. */
export function runCount(duration: number, cap: number): number {
  if (!(duration > 0)) return 1;
  return Math.max(2, Math.min(cap, Math.round(duration * 30) + 1));
}

/** Index of the frame of an evenly spaced run [start, end] nearest to time t. */
export function nearestFrame(start: number, end: number, count: number, t: number): number {
  if (count <= 1 || end <= start) return 0;
  const i = Math.round(((t - start) / (end - start)) * (count - 1));
  return Math.min(count - 1, Math.max(0, i));
}

/** Does the LSP range contain the position (end exclusive, except an empty range holds its start)? */
export function rangeContains(r: LspRange, p: LspPosition): boolean {
  const before = (a: LspPosition, b: LspPosition) => a.line < b.line || (a.line === b.line && a.character <= b.character);
  return before(r.start, p) && (before(p, r.end) && !(p.line === r.end.line && p.character === r.end.character)
    || (r.start.line === r.end.line && r.start.character === r.end.character && p.character === r.start.character));
}

/** The object whose declaration holds the cursor: the innermost (smallest) range that contains it. */
export function objectAt(scene: SceneResult, p: LspPosition): SceneObject | null {
  let best: SceneObject | null = null;
  let bestSize = Infinity;
  for (const o of scene.objects) {
    if (!rangeContains(o.range, p)) continue;
    const size = (o.range.end.line - o.range.start.line) * 1e6 + (o.range.end.character - o.range.start.character);
    if (size < bestSize) { best = o; bestSize = size; }
  }
  return best;
}
