// The parts of fdd/scene (docs/lsp.md "Custom requests") the track view, the director and the CS tree
// read, typed. No VS Code or DOM imports.
import type { LspRange } from "../preview/protocol";

export interface Displacement { kind: string; params?: number[]; name?: string }
export interface AtState {
  ta: number; tb: number; interpolation: string; va?: number; vb?: number;
  position: { point: number[] } | { ref: string } | null;
  lookAt: { ref: string; manner: string } | null;
  displacements: Displacement[];
  range: LspRange | null;
}
export interface SurfaceState {
  ta: number; tb: number; interpolation: string; kind: string;
  texture?: string; diffuse?: number[]; picture?: string;
  range: LspRange | null;
}
export interface ModelObject {
  id: number; name: string; kind: string; parent: string | null;
  range: LspRange | null; nameRange: LspRange | null; autoNamed: boolean; dialect?: string;
  track: AtState[]; surface: SurfaceState[];
}
export interface TreeNode { name: string; children: TreeNode[] }
export interface Cut { time: number; camera: string; range: LspRange | null }
export interface ModelScene {
  version: number; duration: number; fps: number; size: [number, number];
  errors: number; warnings: number;
  objects: ModelObject[]; tree: TreeNode[]; cameras: string[]; cuts: Cut[];
  ambient: number[]; defaultCamera: boolean;
}

/** The gestures' requests: the op-specific part of fdd/edit's params (the client adds uri and version). */
export type EditOp =
  | { op: "moveState"; object: string; track: "at" | "surface"; index: number; delta: number }
  | { op: "resizeState"; object: string; track: "at" | "surface"; index: number; ta: number; tb: number }
  | { op: "addState"; object: string; time: number }
  | { op: "removeState"; object: string; track: "at" | "surface"; index: number }
  | { op: "addCut"; time: number; camera: string }
  | { op: "removeCut"; time: number }
  | { op: "drag"; object: string; time: number; delta: [number, number, number] }
  | { op: "rotate"; object: string; time: number; axis: [number, number, number]; degrees: number }
  | { op: "clearCuts" };

/** Checks a gesture that came from a webview (untrusted) and returns it typed; throws on anything else. */
export function parseEditOp(raw: unknown): EditOp {
  if (typeof raw !== "object" || raw === null) throw new Error("edit: not an object");
  const m = raw as Record<string, unknown>;
  const num = (k: string): number => {
    const v = m[k];
    if (typeof v !== "number" || !Number.isFinite(v)) throw new Error(`edit ${String(m.op)}: ${k} is not a number`);
    return v;
  };
  const str = (k: string): string => {
    const v = m[k];
    if (typeof v !== "string" || v === "") throw new Error(`edit ${String(m.op)}: ${k} is not a name`);
    return v;
  };
  const track = (): "at" | "surface" => {
    const v = m.track ?? "at";
    if (v !== "at" && v !== "surface") throw new Error(`edit ${String(m.op)}: track must be at or surface`);
    return v;
  };
  const index = (): number => {
    const i = num("index");
    if (!Number.isInteger(i) || i < 0) throw new Error(`edit ${String(m.op)}: index must be a whole number >= 0`);
    return i;
  };
  switch (m.op) {
    case "moveState": return { op: "moveState", object: str("object"), track: track(), index: index(), delta: num("delta") };
    case "resizeState": return { op: "resizeState", object: str("object"), track: track(), index: index(), ta: num("ta"), tb: num("tb") };
    case "addState": return { op: "addState", object: str("object"), time: num("time") };
    case "removeState": return { op: "removeState", object: str("object"), track: track(), index: index() };
    case "addCut": return { op: "addCut", time: num("time"), camera: str("camera") };
    case "removeCut": return { op: "removeCut", time: num("time") };
    case "drag": {
      const d = m.delta;
      if (!Array.isArray(d) || d.length !== 3 || !d.every((x) => typeof x === "number" && Number.isFinite(x))) {
        throw new Error("edit drag: delta must be three numbers");
      }
      return { op: "drag", object: str("object"), time: num("time"), delta: [d[0], d[1], d[2]] };
    }
    default: throw new Error(`edit: unknown op ${JSON.stringify(m.op)}`);
  }
}
