// The track view's webview (the thesis's figure D.4): DOM rows of bars on a shared time axis, the cut
// list's row, the time cursor. Gestures: drag a bar (move), drag its ends (resize), snapping to frames
// and other states' times with the overlap shown live; double click where there is no state (AddAT);
// Delete removes the selected state or cut; click or drag on the ruler moves the shared time.
import type { ModelScene } from "../views/scene";
import type { TrackToHost, TrackToWebview } from "./messages";
import { Axis, Drag, Row, barAt, barPart, dragEdit, dragged, overlapping, rows, snap, snapTargets, timeToX, xToTime } from "./model";

declare function acquireVsCodeApi(): { postMessage(m: TrackToHost): void; setState(s: unknown): void };
const vscodeApi = acquireVsCodeApi();
// The document this panel shows, kept for the panel serializer (views/host.ts restorePanel).
vscodeApi.setState({ uri: document.body.dataset.uri ?? "" });
const post = (m: TrackToHost) => vscodeApi.postMessage(m);

const tracks = document.getElementById("tracks") as HTMLDivElement;
const timeLabel = document.getElementById("time-label") as HTMLSpanElement;
const message = document.getElementById("message") as HTMLSpanElement;
const MARGIN = 8;
const SNAP_PX = 6;

let scene: ModelScene | null = null;
let time = 0;
let layout: Row[] = [];
let selected: { kind: "state"; object: string; track: "at" | "surface"; index: number } | { kind: "cut"; time: number } | null = null;

function axis(): Axis {
  const lane = tracks.querySelector<HTMLDivElement>(".lane");
  return { duration: scene?.duration ?? 0, width: lane?.clientWidth ?? 600, margin: MARGIN };
}
const fps = () => (scene && scene.fps > 0 ? scene.fps : 25);
const pxPerSecond = () => { const a = axis(); return a.duration > 0 ? (a.width - 2 * MARGIN) / a.duration : 1; };

function say(text: string, error: boolean): void {
  message.textContent = text;
  message.classList.toggle("error", error);
}

function el(tag: string, cls: string, text?: string): HTMLElement {
  const e = document.createElement(tag);
  e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}

function build(): void {
  tracks.replaceChildren();
  if (!scene) return;
  layout = rows(scene);
  const ruler = el("div", "row ruler");
  ruler.append(el("div", "name", "time"), el("div", "lane ruler-lane"));
  tracks.append(ruler);
  for (const r of layout) {
    const row = el("div", `row track-${r.track}`);
    row.dataset.object = r.object; row.dataset.track = r.track;
    const name = el("div", "name", `${r.track === "at" ? r.object : "surface"}`);
    name.style.paddingLeft = `${4 + r.depth * 12 + (r.track === "surface" ? 12 : 0)}px`;
    name.title = r.track === "at" ? `${r.object}: AT track` : `${r.object}: surface track`;
    const lane = el("div", "lane");
    for (const b of r.bars) {
      const bar = el("div", `state${b.ta === b.tb ? " key" : ""}${b.movable ? "" : " fixed"}`, b.label);
      bar.dataset.index = String(b.index);
      bar.dataset.ta = String(b.ta); bar.dataset.tb = String(b.tb);
      bar.title = `[${b.ta}, ${b.tb}] ${b.label}${b.movable ? "" : " (the declaration's shorthand: fixed at 0)"}`;
      lane.append(bar);
    }
    row.append(name, lane);
    tracks.append(row);
  }
  const cuts = el("div", "row cuts");
  cuts.append(el("div", "name", "cuts"));
  const lane = el("div", "lane");
  for (const c of scene.cuts) {
    const m = el("div", "cut", c.camera);
    m.dataset.time = String(c.time);
    m.title = `cut ${c.time} ${c.camera}`;
    lane.append(m);
  }
  cuts.append(lane);
  tracks.append(cuts);
  tracks.append(el("div", "cursor"));
  place();
}

/** Positions bars, cuts and the cursor for the current width (also after a resize). */
function place(): void {
  const a = axis();
  for (const row of tracks.querySelectorAll<HTMLDivElement>(".row[data-object]")) {
    for (const bar of row.querySelectorAll<HTMLDivElement>(".state")) {
      const x0 = timeToX(a, Number(bar.dataset.ta)), x1 = timeToX(a, Number(bar.dataset.tb));
      bar.style.left = `${x0 - (x1 - x0 < 6 ? 3 : 0)}px`;
      bar.style.width = `${Math.max(x1 - x0, 6)}px`;
      const sel = selected?.kind === "state" && selected.object === row.dataset.object && selected.track === row.dataset.track
        && selected.index === Number(bar.dataset.index);
      bar.classList.toggle("selected", sel);
      bar.classList.remove("overlap");
    }
  }
  for (const c of tracks.querySelectorAll<HTMLDivElement>(".cut")) {
    c.style.left = `${timeToX(a, Number(c.dataset.time))}px`;
    c.classList.toggle("selected", selected?.kind === "cut" && selected.time === Number(c.dataset.time));
  }
  const cursor = tracks.querySelector<HTMLDivElement>(".cursor");
  const lane = tracks.querySelector<HTMLDivElement>(".lane");
  if (cursor && lane) cursor.style.left = `${lane.offsetLeft + timeToX(a, time)}px`;
  timeLabel.textContent = `t = ${time.toFixed(2)} s`;
  tracks.dataset.time = time.toFixed(3);
}

function setTime(t: number, tell: boolean): void {
  time = Math.min(scene?.duration ?? 0, Math.max(0, t));
  place();
  if (tell) post({ type: "time", time });
}

function laneTime(lane: HTMLElement, clientX: number): number {
  return xToTime(axis(), clientX - lane.getBoundingClientRect().left);
}

// ---------------------------------------------------------------- gestures

let drag: (Drag & { el: HTMLDivElement; x0: number; to: { ta: number; tb: number } | null; row: Row }) | null = null;
let scrubbing = false;

tracks.addEventListener("mousedown", (e) => {
  const target = e.target as HTMLElement;
  tracks.focus();
  if (target.closest(".ruler") || target.classList.contains("cursor")) {
    scrubbing = true;
    const lane = tracks.querySelector<HTMLDivElement>(".ruler-lane")!;
    setTime(Math.round(laneTime(lane, e.clientX) * fps()) / fps(), true);
    e.preventDefault();
    return;
  }
  const cut = target.closest<HTMLDivElement>(".cut");
  if (cut) {
    selected = { kind: "cut", time: Number(cut.dataset.time) };
    place();
    post({ type: "revealCut", time: selected.time });
    return;
  }
  const bar = target.closest<HTMLDivElement>(".state");
  if (!bar) return;
  const rowEl = bar.closest<HTMLDivElement>(".row")!;
  const row = layout.find((r) => r.object === rowEl.dataset.object && r.track === rowEl.dataset.track)!;
  const b = row.bars[Number(bar.dataset.index)];
  selected = { kind: "state", object: row.object, track: row.track, index: b.index };
  place();
  post({ type: "reveal", object: row.object, track: row.track, index: b.index });
  if (!b.movable) return;
  const part = barPart(e.clientX - bar.getBoundingClientRect().left, bar.getBoundingClientRect().width);
  drag = { object: row.object, track: row.track, index: b.index, part, ta: b.ta, tb: b.tb, el: bar, x0: e.clientX, to: null, row };
  e.preventDefault();
});

window.addEventListener("mousemove", (e) => {
  if (scrubbing) {
    const lane = tracks.querySelector<HTMLDivElement>(".ruler-lane")!;
    setTime(Math.round(laneTime(lane, e.clientX) * fps()) / fps(), true);
    return;
  }
  if (!drag || !scene) return;
  const dt = (e.clientX - drag.x0) / pxPerSecond();
  const targets = snapTargets(scene, { object: drag.object, track: drag.track, index: drag.index });
  drag.to = dragged(drag, dt, fps(), targets, SNAP_PX / pxPerSecond());
  const a = axis();
  const x0 = timeToX(a, drag.to.ta), x1 = timeToX(a, drag.to.tb);
  drag.el.style.left = `${x0 - (x1 - x0 < 6 ? 3 : 0)}px`;
  drag.el.style.width = `${Math.max(x1 - x0, 6)}px`;
  const clash = overlapping(drag.row.bars, drag.index, drag.to.ta, drag.to.tb);
  const bad = clash !== null || drag.to.ta > drag.to.tb || drag.to.ta < 0;
  drag.el.classList.toggle("overlap", bad);
  drag.el.dataset.live = `${drag.to.ta}:${drag.to.tb}`;
  say(clash !== null ? `[${drag.to.ta.toFixed(2)}, ${drag.to.tb.toFixed(2)}] overlaps state ${clash}`
    : drag.to.ta > drag.to.tb ? "ta > tb" : `[${drag.to.ta.toFixed(2)}, ${drag.to.tb.toFixed(2)}]`, bad);
});

window.addEventListener("mouseup", () => {
  scrubbing = false;
  const d = drag;
  drag = null;
  if (!d || !d.to) return;
  const op = dragEdit(d, d.to);
  if (op) post({ type: "edit", op });
  else place();
});

tracks.addEventListener("dblclick", (e) => {
  const target = e.target as HTMLElement;
  if (!scene || target.closest(".state") || target.closest(".cut")) return;
  const rowEl = target.closest<HTMLDivElement>(".row[data-object]");
  const lane = rowEl?.querySelector<HTMLDivElement>(".lane");
  if (!rowEl || !lane || rowEl.dataset.track !== "at") return;
  const row = layout.find((r) => r.object === rowEl.dataset.object && r.track === "at")!;
  const t = snap(laneTime(lane, e.clientX), fps(), snapTargets(scene), SNAP_PX / pxPerSecond());
  if (barAt(row, t, 0)) { say(`${row.object} has a state at ${t.toFixed(2)} s`, true); return; }
  post({ type: "edit", op: { op: "addState", object: row.object, time: Math.round(t * 1e6) / 1e6 } });
});

tracks.addEventListener("keydown", (e) => {
  if (e.key !== "Delete" && e.key !== "Backspace") return;
  e.preventDefault();
  if (selected?.kind === "state") {
    post({ type: "edit", op: { op: "removeState", object: selected.object, track: selected.track, index: selected.index } });
  } else if (selected?.kind === "cut") {
    post({ type: "edit", op: { op: "removeCut", time: selected.time } });
  }
  selected = null;
});

new ResizeObserver(() => place()).observe(tracks);

window.addEventListener("message", (ev: MessageEvent<TrackToWebview>) => {
  const m = ev.data;
  switch (m.type) {
    case "scene":
      scene = m.scene;
      if (selected?.kind === "state") {
        const s = selected;
        const o = scene.objects.find((x) => x.name === s.object);
        if (!o || !(s.track === "at" ? o.track : o.surface)[s.index]) selected = null;
      }
      build();
      tracks.dataset.version = String(scene.version);
      return;
    case "time":
      setTime(m.time, false);
      return;
    case "message":
      // After a gesture: a refused one puts its bar back where the text has it.
      if (!drag) place();
      say(m.text, m.error);
      return;
  }
});

post({ type: "ready" });
