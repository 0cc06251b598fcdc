// The CS tree's items from fdd/scene (the thesis's CS tree view): the ambient light and the camera a
// scene without one gets first, as the thesis lists them, then the hierarchy of coordinate systems
// (parents via `in`), under each object its keys (AT states) and what positions it (`p NAME`, a
// look-at). Plain TypeScript, unit-tested; tree.ts turns these into VS Code TreeItems.
import type { LspRange } from "../preview/protocol";
import type { ModelScene, TreeNode } from "../views/scene";

export interface CsItem {
  label: string;
  description: string;
  kind: "ambient" | "camera" | "object" | "key" | "positioned";
  range: LspRange | null;
  children: CsItem[];
}

const fmt = (x: number) => String(Math.round(x * 1000) / 1000);

export function csItems(scene: ModelScene): CsItem[] {
  const out: CsItem[] = [];
  out.push({ label: "ambient light", description: `(${scene.ambient.map(fmt).join(", ")})`, kind: "ambient", range: null, children: [] });
  if (scene.defaultCamera) {
    out.push({ label: "default camera", description: "the engine's: the scene has none", kind: "camera", range: null, children: [] });
  }
  const byName = new Map(scene.objects.map((o) => [o.name, o]));
  const positions = new Map<string, string[]>(); // object -> what it positions
  for (const o of scene.objects) {
    for (const s of o.track) {
      if (s.position && "ref" in s.position) positions.set(s.position.ref, [...(positions.get(s.position.ref) ?? []), `${o.name} (p)`]);
      if (s.lookAt) positions.set(s.lookAt.ref, [...(positions.get(s.lookAt.ref) ?? []), `${o.name} (${s.lookAt.manner})`]);
    }
  }
  const node = (n: TreeNode): CsItem => {
    const o = byName.get(n.name);
    const keys: CsItem[] = (o?.track ?? []).map((s) => ({
      label: s.ta === s.tb ? `at ${fmt(s.ta)}` : `at ${fmt(s.ta)}..${fmt(s.tb)}`,
      description: [s.interpolation,
        s.position ? ("point" in s.position ? `p (${s.position.point.map(fmt).join(", ")})` : `p ${s.position.ref}`) : "",
        s.lookAt ? `${s.lookAt.manner} ${s.lookAt.ref}` : "",
        ...s.displacements.map((d) => d.name ? `d ${d.name}` : d.kind)].filter(Boolean).join(" "),
      kind: "key", range: s.range, children: [] }));
    const positioned: CsItem[] = (positions.get(n.name) ?? []).map((what) => ({
      label: `positions ${what}`, description: "", kind: "positioned", range: null, children: [] }));
    return { label: n.name, description: o ? o.kind : "", kind: o?.kind === "camera" ? "camera" : "object",
      range: o?.nameRange ?? o?.range ?? null, children: [...n.children.map(node), ...keys, ...positioned] };
  };
  out.push(...scene.tree.map(node));
  return out;
}
