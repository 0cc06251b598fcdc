// The track view's logic, free of VS Code and the DOM (the webview and the unit tests import it): the
// rows of fdd/scene (the thesis's figure D.4: one row per object, its AT and surface tracks as
// sub-rows, the cut list on its own row), the time axis, snapping while a bar is dragged, the live
// overlap check, hit-testing, and the fdd/edit request a finished gesture makes. The server decides;
// what is checked here is only shown (a refused gesture shows the server's message).
import type { EditOp, ModelScene } from "../views/scene";

export type TrackKind = "at" | "surface";
export interface Bar { index: number; ta: number; tb: number; label: string; movable: boolean }
export interface Row { object: string; track: TrackKind; depth: number; bars: Bar[] }

/** Rows in the CS tree's order (children under their parent, indented by depth): each object's AT
 * row, then its surface row when it has surface states. */
export function rows(scene: ModelScene): Row[] {
  const byName = new Map(scene.objects.map((o) => [o.name, o]));
  const out: Row[] = [];
  const seen = new Set<string>();
  const visit = (name: string, depth: number) => {
    const o = byName.get(name);
    if (!o || seen.has(name)) return;
    seen.add(name);
    out.push({ object: o.name, track: "at", depth, bars: o.track.map((s, i) => ({
      index: i, ta: s.ta, tb: s.tb, label: atLabel(s), movable: s.range !== null })) });
    if (o.surface.length > 0) {
      out.push({ object: o.name, track: "surface", depth, bars: o.surface.map((s, i) => ({
        index: i, ta: s.ta, tb: s.tb, label: `${s.interpolation} ${s.kind}${s.texture ? ` ${s.texture}` : ""}`,
        movable: s.range !== null })) });
    }
  };
  const walk = (nodes: ModelScene["tree"], depth: number) => {
    for (const n of nodes) { visit(n.name, depth); walk(n.children, depth + 1); }
  };
  walk(scene.tree, 0);
  for (const o of scene.objects) visit(o.name, 0); // whatever the tree left out (a cycle's rest)
  return out;
}

/** A state's label: its interpolation and its displacements, as the thesis's track editor shows them. */
export function atLabel(s: ModelScene["objects"][number]["track"][number]): string {
  const parts = [s.interpolation];
  if (s.position && "ref" in s.position) parts.push(`p ${s.position.ref}`);
  if (s.lookAt) parts.push(`${s.lookAt.manner} ${s.lookAt.ref}`);
  for (const d of s.displacements) parts.push(d.name ? `d ${d.name}` : d.kind);
  return parts.join(" · ");
}

/** The time axis: [0, duration] onto [margin, width - margin] pixels. */
export interface Axis { duration: number; width: number; margin: number }
export function timeToX(a: Axis, t: number): number {
  const span = Math.max(a.width - 2 * a.margin, 1);
  return a.margin + (a.duration > 0 ? (t / a.duration) * span : 0);
}
export function xToTime(a: Axis, x: number): number {
  const span = Math.max(a.width - 2 * a.margin, 1);
  const t = a.duration > 0 ? ((x - a.margin) / span) * a.duration : 0;
  return Math.min(a.duration, Math.max(0, t));
}

/** The times a dragged end snaps to: every other state's ta and tb in the scene, and the cuts. */
export function snapTargets(scene: ModelScene, exclude?: { object: string; track: TrackKind; index: number }): number[] {
  const out = new Set<number>();
  for (const o of scene.objects) {
    for (const track of ["at", "surface"] as const) {
      (track === "at" ? o.track : o.surface).forEach((s, i) => {
        if (exclude && exclude.object === o.name && exclude.track === track && exclude.index === i) return;
        out.add(s.ta); out.add(s.tb);
      });
    }
  }
  for (const c of scene.cuts) out.add(c.time);
  return [...out].sort((a, b) => a - b);
}

/** Snaps a time: to the nearest target within `tolerance` seconds, else to the nearest frame (1/fps). */
export function snap(t: number, fps: number, targets: number[], tolerance: number): number {
  let best: number | null = null;
  for (const x of targets) if (Math.abs(x - t) <= tolerance && (best === null || Math.abs(x - t) < Math.abs(best - t))) best = x;
  if (best !== null) return best;
  if (!(fps > 0)) throw new Error(`snap: fps must be > 0, got ${fps}`);
  return Math.round(t * fps) / fps;
}

/** The index of the first other state of `bars` that [ta, tb] would overlap (the checker's E302: two
 * states share more than an end point, or a zero-length state lies inside another), or null. */
export function overlapping(bars: Bar[], index: number, ta: number, tb: number): number | null {
  for (const b of bars) {
    if (b.index === index) continue;
    const shared = Math.min(tb, b.tb) - Math.max(ta, b.ta);
    if (shared > 1e-9) return b.index;
    if (ta === tb && b.ta < ta && ta < b.tb) return b.index;
    if (b.ta === b.tb && ta < b.ta && b.ta < tb) return b.index;
    if (ta === b.ta && tb === b.tb) return b.index;
  }
  return null;
}

/** Which part of a bar a pointer at `x` (pixels from the bar's left edge, the bar `width` wide) grabs:
 * within `grip` pixels of an end that end (resize), else the body (move). A zero-length bar is moved. */
export type Part = "start" | "end" | "body";
export function barPart(x: number, width: number, grip = 5): Part {
  if (width < 3 * grip) return "body";
  if (x <= grip) return "start";
  if (x >= width - grip) return "end";
  return "body";
}

/** The bar of `row` at time t (pixels of tolerance `tol` seconds for zero-length ones), or null: where a
 * double click adds a state only when this is null. */
export function barAt(row: Row, t: number, tol: number): Bar | null {
  for (const b of row.bars) if (t >= b.ta - tol && t <= b.tb + tol) return b;
  return null;
}

export interface Drag { object: string; track: TrackKind; index: number; part: Part; ta: number; tb: number }

/** Where a drag puts the state when the pointer moved by `dt` seconds: both ends for the body, one for
 * an end; the moving end snapped (snap()). */
export function dragged(d: Drag, dt: number, fps: number, targets: number[], tolerance: number): { ta: number; tb: number } {
  if (d.part === "body") {
    // The end that lands on another state's time (or a cut) leads, the closer if both do; else the
    // start snaps to a frame. The other end keeps the length.
    const near = (t: number) => targets.reduce<number | null>((best, x) =>
      Math.abs(x - t) <= tolerance && (best === null || Math.abs(x - t) < Math.abs(best - t)) ? x : best, null);
    const a = near(d.ta + dt), b = near(d.tb + dt);
    let shift: number;
    if (a !== null && (b === null || Math.abs(a - (d.ta + dt)) <= Math.abs(b - (d.tb + dt)))) shift = a - d.ta;
    else if (b !== null) shift = b - d.tb;
    else shift = snap(d.ta + dt, fps, [], 0) - d.ta;
    return { ta: round6(d.ta + shift), tb: round6(d.tb + shift) };
  }
  if (d.part === "start") return { ta: snap(d.ta + dt, fps, targets, tolerance), tb: d.tb };
  return { ta: d.ta, tb: snap(d.tb + dt, fps, targets, tolerance) };
}

/** The fdd/edit op of a finished drag, or null when it put the state where it was. */
export function dragEdit(d: Drag, to: { ta: number; tb: number }): EditOp | null {
  const eq = (a: number, b: number) => Math.abs(a - b) < 1e-9;
  if (eq(to.ta, d.ta) && eq(to.tb, d.tb)) return null;
  if (d.part === "body") return { op: "moveState", object: d.object, track: d.track, index: d.index, delta: round6(to.ta - d.ta) };
  return { op: "resizeState", object: d.object, track: d.track, index: d.index, ta: round6(to.ta), tb: round6(to.tb) };
}

export function round6(x: number): number {
  return Math.round(x * 1e6) / 1e6;
}
