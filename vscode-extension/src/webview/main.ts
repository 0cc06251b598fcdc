// The preview webview: draws fdd/frames' wireframe lines on a canvas, plays them at 30 fps from one
// fetched run, and drives the free camera with the thesis's mouse navigation (camera.ts). It never
// changes the scene text: navigation only changes the view sent with the next fdd/frames request.
import * as cam from "../camera";
import * as gesture from "../editor/drag";
import { contentBox, pick } from "../preview/geometry";
import {
  DEFAULT_OPTIONS, Frame, FramesResult, PreviewState, SceneResult, ToHost, ToWebview, ViewOptions, ViewRequest,
  nearestFrame, runCount,
} from "../preview/protocol";

interface VsCodeApi { postMessage(m: ToHost): void; getState(): unknown; setState(s: unknown): void }
declare function acquireVsCodeApi(): VsCodeApi;
const vscode = acquireVsCodeApi();
const MAX_FRAMES = Number(document.body.dataset.maxFrames ?? "301");

const $ = <T extends HTMLElement>(id: string): T => {
  const el = document.getElementById(id);
  if (!el) throw new Error(`preview: #${id} is missing`);
  return el as T;
};
const canvas = $<HTMLCanvasElement>("view");
const ctx = canvas.getContext("2d") as CanvasRenderingContext2D;
const slider = $<HTMLInputElement>("time");
const timeLabel = $<HTMLSpanElement>("time-label");
const playBtn = $<HTMLButtonElement>("play");
const loopBox = $<HTMLInputElement>("loop");
const speedSel = $<HTMLSelectElement>("speed");
const cameraSel = $<HTMLSelectElement>("camera");
const statusEl = $<HTMLSpanElement>("status");
const focusLabel = $<HTMLSpanElement>("focus");

const saved = vscode.getState() as Partial<PreviewState> | undefined;
const state: PreviewState = {
  uri: saved?.uri ?? (document.body.dataset.uri ?? ""),
  time: saved?.time ?? 0, playing: false, loop: saved?.loop ?? true, speed: saved?.speed ?? 1,
  camera: saved?.camera ?? "active", free: saved?.free ?? null,
  options: { ...DEFAULT_OPTIONS, ...(saved?.options ?? {}) },
  focus: saved?.focus ?? null,
};
let scene: SceneResult | null = null;
let run: { start: number; end: number; count: number; result: FramesResult } | null = null;
let single: { time: number; frame: Frame } | null = null;
let seq = 0;
let acceptedRun = -1;
let highlight: number | null = null;
let selected: number | null = null;
let pendingFit = 0; // fits still to do once the next frame arrives (a fit assumes the content's depth, so twice)

function save(): void {
  vscode.setState({ ...state, playing: false });
}

function post(m: ToHost): void {
  vscode.postMessage(m);
}

function duration(): number {
  return scene && scene.duration > 0 ? scene.duration : 0;
}

function cameraSpec() {
  if (state.camera === "active") return { kind: "active" as const };
  if (state.camera === "free") return cam.toRequest(state.free ?? (state.free = cam.defaultFreeCamera()));
  return { kind: "named" as const, name: state.camera.named };
}

function size(): { width: number; height: number } {
  return { width: Math.max(1, Math.round(canvas.clientWidth)), height: Math.max(1, Math.round(canvas.clientHeight)) };
}

function request(purpose: "run" | "single"): void {
  const { width, height } = size();
  const d = duration();
  const view: ViewRequest = purpose === "run"
    ? { purpose, start: 0, end: d, count: runCount(d, MAX_FRAMES), width, height, camera: cameraSpec(), options: state.options,
      focus: state.focus }
    : { purpose, start: state.time, end: state.time, count: 1, width, height, camera: cameraSpec(), options: state.options,
      focus: state.focus };
  seq += 1;
  canvas.dataset.requests = String(seq); // how many fdd/frames requests this view made (the e2e test reads it)
  post({ type: "view", seq, view });
}

let runTimer: number | undefined;
function requestRunSoon(ms = 250): void {
  window.clearTimeout(runTimer);
  runTimer = window.setTimeout(() => request("run"), ms);
}

function currentFrame(): Frame | null {
  if (single && (!run || Math.abs(single.time - state.time) < 1e-9)) return single.frame;
  if (!run || run.result.frames.length === 0) return single?.frame ?? null;
  return run.result.frames[nearestFrame(run.start, run.end, run.result.frames.length, state.time)];
}

function color(name: string, fallback: string): string {
  const v = getComputedStyle(document.body).getPropertyValue(name).trim();
  return v || fallback;
}

// Keys are drawn with their control crosses in cyan, as the thesis's editor draws control points.
const CYAN = "--vscode-terminal-ansiCyan";
const KIND_COLOURS: Record<string, string> = {
  camera: "--vscode-charts-purple", light: "--vscode-charts-yellow", key: CYAN,
  plane: "--vscode-charts-blue", curve: "--vscode-charts-orange", chain: "--vscode-charts-orange",
  parabola: "--vscode-charts-orange",
};

function draw(): void {
  const dpr = window.devicePixelRatio || 1;
  const { width, height } = size();
  if (canvas.width !== Math.round(width * dpr) || canvas.height !== Math.round(height * dpr)) {
    canvas.width = Math.round(width * dpr);
    canvas.height = Math.round(height * dpr);
  }
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.fillStyle = color("--vscode-editor-background", "#1e1e1e");
  ctx.fillRect(0, 0, width, height);
  const frame = currentFrame();
  const fg = color("--vscode-editor-foreground", "#d4d4d4");
  const grid = color("--vscode-editorLineNumber-foreground", "#6e7681");
  const hi = color("--vscode-charts-red", "#f14c4c");
  const kinds = new Map<number, string>();
  for (const o of run?.result.objects ?? []) kinds.set(o.id, o.kind);
  if (frame) {
    // Scale the server's pixels to this canvas (it may have been resized since the request).
    const src = run?.result ?? { width, height };
    const sx = width / src.width, sy = height / src.height;
    for (const pass of [0, 1]) {
      for (const line of frame.lines) {
        const isHi = line.object >= 0 && (line.object === highlight || line.object === selected);
        if ((pass === 1) !== isHi) continue; // highlighted lines on top
        const kind = kinds.get(line.object);
        ctx.strokeStyle = line.object < 0 ? grid : isHi ? hi : color(KIND_COLOURS[kind ?? ""] ?? "", fg);
        ctx.lineWidth = line.object < 0 ? 0.6 : isHi ? 2.5 : 1.2;
        ctx.beginPath();
        const p = line.points;
        for (let i = 0; i + 1 < p.length; i += 2) {
          if (i === 0) ctx.moveTo(p[i] * sx, p[i + 1] * sy);
          else ctx.lineTo(p[i] * sx, p[i + 1] * sy);
        }
        ctx.stroke();
      }
    }
    canvas.dataset.camera = frame.camera ?? "free";
    drawControls(frame, sx, sy);
  } else {
    ctx.fillStyle = color("--vscode-descriptionForeground", "#888");
    ctx.font = `${color("--vscode-font-size", "13px")} ${color("--vscode-font-family", "sans-serif")}`;
    ctx.textAlign = "center";
    ctx.fillText(scene ? "Drawing the scene…" : "No scene yet", width / 2, height / 2);
  }
  canvas.dataset.time = state.time.toFixed(3);
  const d = duration();
  timeLabel.textContent = `${state.time.toFixed(2)} / ${d.toFixed(2)} s`;
  if (document.activeElement !== slider) slider.value = String(state.time);
}

// ---------------------------------------------------------------- editor mode: control points and gestures

/** The object the editor's gestures and control points are about: the one clicked, else the one whose
 * declaration holds the text cursor. */
function current(): number | null {
  return selected ?? highlight;
}

function controlsOf(frame: Frame | null, object: number | null): gesture.Controls | null {
  if (!frame || object === null) return null;
  return frame.controls?.find((c) => c.object === object) ?? null;
}

function cross(x: number, y: number, r: number): void {
  ctx.moveTo(x - r, y); ctx.lineTo(x + r, y);
  ctx.moveTo(x, y - r); ctx.lineTo(x, y + r);
}

/** The selected object's control points: a cyan cross at its origin and one at the tip of each of its
 * parent's axes (the handles an axis drag starts on), labelled x, y, z; and the gesture under way. */
function drawControls(frame: Frame, sx: number, sy: number): void {
  const c = controlsOf(frame, current());
  const src = run?.result ?? size();
  if (!c || !frame.view) { delete canvas.dataset.handles; return; }
  const h = gesture.handleTips(frame.view, c, src.width, src.height);
  if (!h) { delete canvas.dataset.handles; return; }
  const cyan = color(CYAN, "#11a8cd");
  ctx.strokeStyle = cyan;
  ctx.fillStyle = cyan;
  ctx.lineWidth = 1.2;
  ctx.font = `11px ${color("--vscode-font-family", "sans-serif")}`;
  ctx.textAlign = "center";
  const ox = h.origin[0] * sx, oy = h.origin[1] * sy;
  ctx.beginPath();
  cross(ox, oy, 5);
  h.tips.forEach((t, i) => {
    if (!t) return;
    ctx.moveTo(ox, oy); ctx.lineTo(t[0] * sx, t[1] * sy);
    cross(t[0] * sx, t[1] * sy, 4);
  });
  ctx.stroke();
  h.tips.forEach((t, i) => { if (t) ctx.fillText(gesture.AXIS_NAMES[i], t[0] * sx + 9, t[1] * sy - 6); });
  // where the e2e test (and a person reading the DOM) finds the handles, in canvas pixels
  canvas.dataset.handles = JSON.stringify({ object: c.object, origin: [ox, oy],
    tips: h.tips.map((t) => (t ? [t[0] * sx, t[1] * sy] : null)) });
  if (objectDrag && objectDrag.moved) {
    const r = canvas.getBoundingClientRect();
    ctx.strokeStyle = color("--vscode-charts-red", "#f14c4c");
    ctx.setLineDash([4, 3]);
    ctx.beginPath();
    const ax = objectDrag.axis;
    if (ax !== null && h.tips[ax]) { // the constraint: the axis through the origin
      const t = h.tips[ax] as [number, number];
      const k = 20;
      ctx.moveTo(ox - (t[0] * sx - ox) * k, oy - (t[1] * sy - oy) * k);
      ctx.lineTo(ox + (t[0] * sx - ox) * k, oy + (t[1] * sy - oy) * k);
    }
    ctx.moveTo(objectDrag.x - r.left, objectDrag.y - r.top);
    ctx.lineTo(objectDrag.nowX - r.left, objectDrag.nowY - r.top);
    ctx.stroke();
    ctx.setLineDash([]);
  }
}

// X, Y or Z held during a Ctrl+drag: along (or, with Shift, about) that axis of the parent's CS.
let axisKey: gesture.Axis | null = null;
window.addEventListener("keydown", (e) => {
  const i = "xyz".indexOf(e.key.toLowerCase());
  if (i >= 0 && !e.repeat) axisKey = i as gesture.Axis;
});
window.addEventListener("keyup", (e) => { if ("xyz".includes(e.key.toLowerCase())) axisKey = null; });
window.addEventListener("blur", () => { axisKey = null; });

function frameScale(): { src: { width: number; height: number }; kx: number; ky: number } {
  const { width, height } = size();
  const src = run?.result ?? { width, height };
  return { src, kx: src.width / width, ky: src.height / height };
}

/** The finished gesture as fdd/edit params for the host, in the frame's pixels; throws with a message
 * when it cannot be done (an axis seen end on, the object behind the camera). */
function gestureEdit(d: NonNullable<typeof objectDrag>, endX: number, endY: number): ToHost | null {
  const frame = currentFrame();
  const c = controlsOf(frame, d.object);
  if (!frame?.view || !c) throw new Error("the object is not drawn at this time");
  const { src, kx, ky } = frameScale();
  const r = canvas.getBoundingClientRect();
  const from: [number, number] = [(d.x - r.left) * kx, (d.y - r.top) * ky];
  const to: [number, number] = [(endX - r.left) * kx, (endY - r.top) * ky];
  const base = { type: "editObject" as const, object: d.object, time: state.time };
  if (d.rotate) {
    const axisDir = c.parentAxes[d.axis ?? 2];
    const degrees = gesture.rotationDegrees(frame.view, c.origin, axisDir, from, to, src.width, src.height);
    return Math.abs(degrees) < 0.01 ? null : { ...base, op: "rotate", axis: axisDir, degrees };
  }
  const dx = to[0] - from[0], dy = to[1] - from[1];
  const delta = d.axis === null ? gesture.viewPlaneDrag(frame.view, c.origin, dx, dy, src.height)
    : gesture.axisDrag(frame.view, c.origin, c.parentAxes[d.axis], dx, dy, src.width, src.height);
  return { ...base, op: "drag", delta };
}

// ---------------------------------------------------------------- time and playback

let lastTick = 0;
let lastTimePost = 0;
function tellTime(force = false): void {
  const now = performance.now();
  if (force || now - lastTimePost > 250) {
    lastTimePost = now;
    post({ type: "time", time: state.time, playing: state.playing });
  }
}

function setTime(t: number): void {
  const d = duration();
  state.time = Math.min(d, Math.max(0, t));
  single = null;
  draw();
  tellTime(true);
  save();
}

function tick(now: number): void {
  if (!state.playing) return;
  const dt = lastTick ? (now - lastTick) / 1000 : 0;
  lastTick = now;
  const d = duration();
  let t = state.time + dt * state.speed;
  if (t > d) {
    if (state.loop && d > 0) t = t % d;
    else { t = d; setPlaying(false); }
  }
  state.time = t;
  single = null;
  draw();
  tellTime();
  if (state.playing) requestAnimationFrame(tick);
}

function setPlaying(on: boolean): void {
  state.playing = on && duration() > 0;
  playBtn.textContent = state.playing ? "❚❚" : "▶";
  playBtn.title = state.playing ? "Pause" : "Play";
  playBtn.setAttribute("aria-pressed", String(state.playing));
  if (state.playing) {
    if (state.time >= duration()) state.time = 0;
    lastTick = 0;
    requestAnimationFrame(tick);
  }
  tellTime(true);
  save();
}

function step(dir: number): void {
  setPlaying(false);
  const fps = scene?.fps && scene.fps > 0 ? scene.fps : 25;
  setTime(Math.round(state.time * fps + dir) / fps);
}

playBtn.addEventListener("click", () => setPlaying(!state.playing));
$("step-back").addEventListener("click", () => step(-1));
$("step-forward").addEventListener("click", () => step(1));
slider.addEventListener("input", () => { setPlaying(false); setTime(Number(slider.value)); });
loopBox.checked = state.loop;
loopBox.addEventListener("change", () => { state.loop = loopBox.checked; save(); });
speedSel.value = String(state.speed);
speedSel.addEventListener("change", () => { state.speed = Number(speedSel.value); save(); });

// ---------------------------------------------------------------- camera picker and toggles

function cameraValue(): string {
  return state.camera === "active" ? "active" : state.camera === "free" ? "free" : `named:${state.camera.named}`;
}

function fillCameras(): void {
  const names = scene?.cameras ?? [];
  const want = cameraValue();
  cameraSel.replaceChildren();
  const add = (value: string, label: string) => {
    const o = document.createElement("option");
    o.value = value; o.textContent = label;
    cameraSel.append(o);
  };
  add("active", "Cut list");
  for (const n of names) add(`named:${n}`, `Camera ${n}`);
  add("free", "Free view");
  if (typeof state.camera === "object" && !names.includes(state.camera.named)) state.camera = "active";
  cameraSel.value = cameraValue() === want ? want : cameraValue();
}

function setCamera(value: string): void {
  state.camera = value === "active" ? "active" : value === "free" ? "free" : { named: value.slice("named:".length) };
  cameraSel.value = cameraValue();
  single = null;
  save();
  request("run");
}
cameraSel.addEventListener("change", () => setCamera(cameraSel.value));

for (const k of Object.keys(DEFAULT_OPTIONS) as (keyof ViewOptions)[]) {
  const box = $<HTMLInputElement>(`opt-${k}`);
  box.checked = state.options[k];
  box.addEventListener("change", () => { state.options = { ...state.options, [k]: box.checked }; save(); request("run"); });
}

function fitView(): void {
  if (state.camera !== "free") {
    setCamera("free");
    pendingFit = 2;
    return;
  }
  const frame = currentFrame();
  const box = frame ? contentBox(frame) : null;
  if (!box || !state.free) return;
  const { width, height } = size();
  const src = run?.result ?? { width, height };
  const sx = width / src.width, sy = height / src.height;
  state.free = cam.fit(state.free, { minX: box.minX * sx, maxX: box.maxX * sx, minY: box.minY * sy, maxY: box.maxY * sy },
    width, height);
  save();
  request("single");
  requestRunSoon();
}
function startFit(): void {
  pendingFit = 1;
  fitView();
}
$("fit").addEventListener("click", startFit);

// ---------------------------------------------------------------- mouse: navigation and picking

let drag: { x: number; y: number; moved: boolean; buttons: number } | null = null;
canvas.addEventListener("contextmenu", (e) => e.preventDefault());
// Editor mode (docs/director.md): Ctrl+left drag of an object moves it in the view plane at the current
// time; starting on one of the selected object's axis handles, or with X/Y/Z held, along that axis of
// its parent's CS; with Shift, it turns the object about that axis (z when none). The webview computes
// the world vector or angle (editor/drag.ts) and the host sends it as one fdd/edit (editor/preview.ts).
let objectDrag: { object: number; x: number; y: number; nowX: number; nowY: number; moved: boolean;
  axis: gesture.Axis | null; rotate: boolean } | null = null;
function objectUnder(e: MouseEvent): number | null {
  const frame = currentFrame();
  const r = canvas.getBoundingClientRect();
  const { width, height } = size();
  const src = run?.result ?? { width, height };
  return frame ? pick(frame, (e.clientX - r.left) * src.width / width, (e.clientY - r.top) * src.height / height) : null;
}
canvas.addEventListener("mousedown", (e) => {
  e.preventDefault();
  if (e.ctrlKey && e.button === 0) {
    const frame = currentFrame();
    const cur = controlsOf(frame, current());
    const r = canvas.getBoundingClientRect();
    const { src, kx, ky } = frameScale();
    const handle = cur && frame?.view
      ? gesture.handleAt(frame.view, cur, (e.clientX - r.left) * kx, (e.clientY - r.top) * ky, src.width, src.height) : null;
    const hit = handle !== null && cur ? cur.object : objectUnder(e);
    if (hit !== null) {
      const axis = axisKey ?? (handle !== null && handle !== "origin" ? handle : null);
      objectDrag = { object: hit, x: e.clientX, y: e.clientY, nowX: e.clientX, nowY: e.clientY, moved: false, axis, rotate: e.shiftKey };
      selected = hit;
      canvas.focus();
      draw();
      return;
    }
  }
  drag = { x: e.clientX, y: e.clientY, moved: false, buttons: e.buttons };
});
window.addEventListener("mousemove", (e) => {
  if (objectDrag) {
    objectDrag.nowX = e.clientX; objectDrag.nowY = e.clientY;
    if (axisKey !== null) objectDrag.axis = axisKey;
    objectDrag.moved ||= Math.hypot(e.clientX - objectDrag.x, e.clientY - objectDrag.y) >= 3;
    draw();
    return;
  }
  if (!drag) return;
  const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
  if (!drag.moved && Math.hypot(dx, dy) < 3) return;
  drag.moved = true;
  const g = cam.gestureFor(e.buttons || drag.buttons, e.shiftKey, e.altKey);
  if (!g) return;
  if (state.camera !== "free") {
    state.camera = "free";
    cameraSel.value = "free";
  }
  state.free = cam.navigate(state.free ?? cam.defaultFreeCamera(), g, dx, dy, size().height);
  drag.x = e.clientX; drag.y = e.clientY;
  save();
  request("single");
});
window.addEventListener("mouseup", (e) => {
  if (objectDrag) {
    const d = objectDrag;
    objectDrag = null;
    if (axisKey !== null) d.axis = axisKey;
    if (Math.hypot(e.clientX - d.x, e.clientY - d.y) >= 3) {
      try {
        const m = gestureEdit(d, e.clientX, e.clientY);
        if (m) post(m);
      } catch (err) {
        showStatus(scene?.errors ?? 0, scene?.warnings ?? 0, false, (err as Error).message);
      }
    }
    draw();
    return;
  }
  if (!drag) return;
  const wasDrag = drag.moved;
  const leftClick = (drag.buttons & 1) === 1 && !wasDrag;
  drag = null;
  if (wasDrag) {
    requestRunSoon(50);
    return;
  }
  if (leftClick && e.target === canvas) {
    const frame = currentFrame();
    const r = canvas.getBoundingClientRect();
    const { width, height } = size();
    const src = run?.result ?? { width, height };
    const hit = frame ? pick(frame, (e.clientX - r.left) * src.width / width, (e.clientY - r.top) * src.height / height) : null;
    // Wait out a double click (that fits the view): only a single click selects.
    window.clearTimeout(selectTimer);
    selectTimer = window.setTimeout(() => {
      selected = hit;
      draw();
      if (hit !== null) post({ type: "select", object: hit });
    }, 300);
  }
});
let selectTimer: number | undefined;
canvas.addEventListener("dblclick", (e) => { e.preventDefault(); window.clearTimeout(selectTimer); startFit(); });
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  if (state.camera !== "free") { state.camera = "free"; cameraSel.value = "free"; }
  state.free = cam.wheel(state.free ?? cam.defaultFreeCamera(), e.deltaY);
  save();
  request("single");
  requestRunSoon();
}, { passive: false });

new ResizeObserver(() => { draw(); requestRunSoon(150); }).observe(canvas);

// ---------------------------------------------------------------- messages from the host

function showStatus(errors: number, warnings: number, stale: boolean, message: string | null): void {
  const parts: string[] = [];
  if (errors) parts.push(`${errors} error${errors === 1 ? "" : "s"}`);
  if (warnings) parts.push(`${warnings} warning${warnings === 1 ? "" : "s"}`);
  if (stale) parts.push(run ? "showing the last good scene" : "no scene yet");
  if (message) parts.push(message);
  statusEl.textContent = parts.join(" · ");
  statusEl.dataset.errors = String(errors);
  statusEl.dataset.stale = String(stale);
  statusEl.classList.toggle("error", errors > 0 || message !== null);
}

window.addEventListener("message", (ev: MessageEvent<ToWebview>) => {
  const m = ev.data;
  switch (m.type) {
    case "document":
      state.uri = m.uri;
      document.title = m.fileName;
      save();
      return;
    case "scene": {
      if (state.focus !== null && !m.scene.objects.some((o) => o.name === state.focus)) setFocus(null, false);
      const oldDuration = duration();
      const oldCameras = (scene?.cameras ?? []).join("\n");
      scene = m.scene;
      const d = duration();
      slider.max = String(d);
      slider.step = String(m.scene.fps > 0 ? 1 / m.scene.fps : 0.04);
      if (state.time > d) state.time = d;
      if (oldCameras !== m.scene.cameras.join("\n") || cameraSel.options.length === 0) fillCameras();
      if (!run || d !== oldDuration) request("run");
      draw();
      return;
    }
    case "frames":
      if (m.purpose === "run") {
        if (m.seq < acceptedRun) return;
        acceptedRun = m.seq;
        run = { start: m.result.frames[0]?.time ?? 0, end: m.result.frames[m.result.frames.length - 1]?.time ?? 0,
          count: m.result.frames.length, result: m.result };
        if (single && m.seq >= seq) single = null;
      } else if (m.result.frames[0]) {
        if (m.seq < seq) return; // a newer drag step is on its way
        single = { time: state.time, frame: m.result.frames[0] };
        if (!run) run = { start: state.time, end: state.time, count: 1, result: m.result };
      }
      draw();
      if (pendingFit > 0 && state.camera === "free" && m.purpose === "single") { pendingFit -= 1; fitView(); }
      return;
    case "status":
      showStatus(m.errors, m.warnings, m.stale, m.message);
      return;
    case "setTime":
      if (Math.abs(m.time - state.time) > 1e-9) setTime(m.time);
      return;
    case "focus":
      setFocus(m.object);
      return;
    case "highlight":
      // The text cursor is the selection from here on (a click moved it to the clicked object's name).
      highlight = m.object;
      selected = null;
      draw();
      return;
  }
});

/** Focus (the thesis's §3.9): the floor grid is drawn in this object's CS; null: the world's. */
function setFocus(object: string | null, ask = true): void {
  state.focus = object;
  focusLabel.textContent = object ? `focus: ${object}` : "";
  canvas.dataset.focus = object ?? "";
  save();
  if (ask) { single = null; request("run"); }
}

setPlaying(false);
fillCameras();
setFocus(state.focus, false);
draw();
post({ type: "ready" });
