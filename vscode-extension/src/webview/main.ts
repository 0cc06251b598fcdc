// The preview webview: draws fdd/frames' wireframe lines on a canvas, plays them at 30 fps from one
// fetched run, and drives the free camera with the thesis's mouse navigation (camera.ts). It never
// changes the scene text: navigation only changes the view sent with the next fdd/frames request.
import * as cam from "../camera";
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

const saved = vscode.getState() as Partial<PreviewState> | undefined;
const state: PreviewState = {
  uri: saved?.uri ?? (document.body.dataset.uri ?? ""),
  time: saved?.time ?? 0, playing: false, loop: saved?.loop ?? true, speed: saved?.speed ?? 1,
  camera: saved?.camera ?? "active", free: saved?.free ?? null,
  options: { ...DEFAULT_OPTIONS, ...(saved?.options ?? {}) },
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
    ? { purpose, start: 0, end: d, count: runCount(d, MAX_FRAMES), width, height, camera: cameraSpec(), options: state.options }
    : { purpose, start: state.time, end: state.time, count: 1, width, height, camera: cameraSpec(), options: state.options };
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

const KIND_COLOURS: Record<string, string> = {
  camera: "--vscode-charts-purple", light: "--vscode-charts-yellow", key: "--vscode-charts-green",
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
// Editor mode: Ctrl+left drag of an object moves it in the view plane at the current time (the host
// turns the motion into fdd/edit's drag: editor/preview.ts).
let objectDrag: { object: number; x: number; y: number } | null = null;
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
    const hit = objectUnder(e);
    if (hit !== null) {
      objectDrag = { object: hit, x: e.clientX, y: e.clientY };
      selected = hit;
      draw();
      return;
    }
  }
  drag = { x: e.clientX, y: e.clientY, moved: false, buttons: e.buttons };
});
window.addEventListener("mousemove", (e) => {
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
    const dx = e.clientX - d.x, dy = e.clientY - d.y;
    if (Math.hypot(dx, dy) >= 3) {
      post({ type: "dragObject", object: d.object, time: state.time, dx, dy, height: size().height,
        camera: state.camera === "free" ? state.free : null });
    }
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
    case "highlight":
      // The text cursor is the selection from here on (a click moved it to the clicked object's name).
      highlight = m.object;
      selected = null;
      draw();
      return;
  }
});

setPlaying(false);
fillCameras();
draw();
post({ type: "ready" });
