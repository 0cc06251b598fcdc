// The director's messages between its webview and the extension host. No VS Code or DOM imports.
import type { ModelScene } from "../views/scene";

export interface Tile { camera: string; lines: { object: number; role?: string; points: number[] }[] }

export type DirectorToHost =
  | { type: "ready" }
  | { type: "size"; width: number; height: number }
  | { type: "time"; time: number }
  | { type: "cut"; camera: string }
  | { type: "reset" };

export type DirectorToWebview =
  | { type: "scene"; scene: ModelScene; time: number }
  | { type: "time"; time: number }
  | { type: "tiles"; time: number; active: string | null; width: number; height: number; tiles: Tile[] }
  | { type: "message"; text: string; error: boolean };

export function parseDirectorToHost(raw: unknown): DirectorToHost {
  if (typeof raw !== "object" || raw === null) throw new Error("director message: not an object");
  const m = raw as Record<string, unknown>;
  const num = (v: unknown, what: string): number => {
    if (typeof v !== "number" || !Number.isFinite(v)) throw new Error(`director message: ${what} is not a number`);
    return v;
  };
  switch (m.type) {
    case "ready": return { type: "ready" };
    case "reset": return { type: "reset" };
    case "time": return { type: "time", time: num(m.time, "time") };
    case "size": {
      const w = Math.round(num(m.width, "width")), h = Math.round(num(m.height, "height"));
      if (w < 1 || h < 1 || w > 8192 || h > 8192) throw new Error(`director message: tile size ${w}x${h} out of 1..8192`);
      return { type: "size", width: w, height: h };
    }
    case "cut":
      if (typeof m.camera !== "string" || m.camera === "") throw new Error("director message: cut needs a camera name");
      return { type: "cut", camera: m.camera };
    default: throw new Error(`director message: unknown type ${JSON.stringify(m.type)}`);
  }
}
