// A small fdd/scene result (docs/lsp.md) for the views' unit tests: a camera looking at a ball that sits
// in a floor positioned by a key, two cuts.
import type { ModelScene } from "../../src/views/scene";

const R = { start: { line: 0, character: 0 }, end: { line: 0, character: 1 } };
const at = (ta: number, tb: number, extra: Partial<ModelScene["objects"][number]["track"][number]> = {}) => ({
  ta, tb, interpolation: "C1", position: { point: [0, 0, 0] }, lookAt: null, displacements: [], range: R, ...extra });

export function scene(): ModelScene {
  return {
    version: 3, duration: 10, fps: 25, size: [320, 240], errors: 0, warnings: 0,
    objects: [
      { id: 0, name: "cam", kind: "camera", parent: null, range: R, nameRange: R, autoNamed: false,
        track: [at(0, 0, { lookAt: { ref: "ball", manner: "target" } })], surface: [] },
      { id: 1, name: "ball", kind: "sphere", parent: "floor", range: R, nameRange: R, autoNamed: false,
        track: [at(0, 0, { range: null }), at(2, 4, { displacements: [{ kind: "wheel", params: [0, 0, 1, 0.5] }] }), at(6, 6)],
        surface: [{ ta: 0, tb: 0, interpolation: "C0", kind: "texture", texture: "chess", range: R }] },
      { id: 2, name: "floor", kind: "plane", parent: null, range: R, nameRange: R, autoNamed: false,
        track: [at(0, 0, { position: { ref: "k1" } })], surface: [] },
      { id: 3, name: "k1", kind: "key", parent: null, range: R, nameRange: R, autoNamed: false, track: [], surface: [] },
    ],
    tree: [{ name: "cam", children: [] }, { name: "floor", children: [{ name: "ball", children: [] }] }, { name: "k1", children: [] }],
    cameras: ["cam"], cuts: [{ time: 0, camera: "cam", range: R }, { time: 5, camera: "cam", range: R }],
    ambient: [0.1, 0.1, 0.1], defaultCamera: false,
  };
}

