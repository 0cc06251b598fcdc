// The director's webview: the cameras' tiles laid out by NXNY (layout.ts), each drawn from its
// fdd/frames lines; the active camera's tile carries the red recording mark; a click cuts to a tile's
// camera at the current time; the slider scrubs the shared time (the mark follows the cut list).
import type { ModelScene } from "../views/scene";
import type { DirectorToHost, DirectorToWebview, Tile } from "./messages";
import { nxny } from "./layout";

declare function acquireVsCodeApi(): { postMessage(m: DirectorToHost): void; setState(s: unknown): void };
const api = acquireVsCodeApi();
// The document this panel shows, kept for the panel serializer (views/host.ts restorePanel).
api.setState({ uri: document.body.dataset.uri ?? "" });
const post = (m: DirectorToHost) => api.postMessage(m);

const tilesEl = document.getElementById("tiles") as HTMLDivElement;
const slider = document.getElementById("time") as HTMLInputElement;
const label = document.getElementById("time-label") as HTMLSpanElement;
const message = document.getElementById("message") as HTMLSpanElement;
let scene: ModelScene | null = null;
let last: Extract<DirectorToWebview, { type: "tiles" }> | null = null;
let sent = { width: 0, height: 0 };

function tiling() {
  const n = Math.max(scene?.cameras.length ?? 1, 1);
  const [aw, ah] = scene?.size ?? [4, 3];
  return nxny(n, Math.max(tilesEl.clientWidth, 1), Math.max(tilesEl.clientHeight, 1), aw, ah);
}

function askSize(): void {
  const t = tiling();
  if (t.tw !== sent.width || t.th !== sent.height) {
    sent = { width: t.tw, height: t.th };
    post({ type: "size", width: t.tw, height: t.th });
  }
}

function drawTile(canvas: HTMLCanvasElement, tile: Tile, w: number, h: number): void {
  const dpr = window.devicePixelRatio || 1;
  canvas.width = Math.round(canvas.clientWidth * dpr); canvas.height = Math.round(canvas.clientHeight * dpr);
  const ctx = canvas.getContext("2d")!;
  const css = getComputedStyle(document.body);
  ctx.fillStyle = css.getPropertyValue("--vscode-editor-background") || "#1e1e1e";
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.setTransform(canvas.width / w, 0, 0, canvas.height / h, 0, 0);
  ctx.lineWidth = w / canvas.width;
  for (const l of tile.lines) {
    ctx.strokeStyle = l.role === "grid" ? (css.getPropertyValue("--vscode-editorLineNumber-foreground") || "#555")
      : (css.getPropertyValue("--vscode-editor-foreground") || "#ddd");
    ctx.beginPath();
    for (let i = 0; i + 3 < l.points.length; i += 4) { ctx.moveTo(l.points[i], l.points[i + 1]); ctx.lineTo(l.points[i + 2], l.points[i + 3]); }
    ctx.stroke();
  }
  ctx.setTransform(1, 0, 0, 1, 0, 0);
}

function render(): void {
  const t = tiling();
  tilesEl.replaceChildren();
  if (!scene) return;
  if (scene.cameras.length === 0) {
    tilesEl.textContent = "The scene has no cameras: the director cuts between named cameras.";
    return;
  }
  for (const [i, cam] of scene.cameras.entries()) {
    const tile = document.createElement("div");
    tile.className = "tile";
    tile.dataset.camera = cam;
    tile.style.left = `${(i % t.nx) * t.tw}px`; tile.style.top = `${Math.floor(i / t.nx) * t.th}px`;
    tile.style.width = `${t.tw}px`; tile.style.height = `${t.th}px`;
    tile.title = `Cut to ${cam} at the current time`;
    const canvas = document.createElement("canvas");
    const name = document.createElement("span");
    name.className = "tile-name"; name.textContent = cam;
    tile.append(canvas, name);
    if (last && last.active === cam) {
      tile.classList.add("recording");
      const rec = document.createElement("span");
      rec.className = "rec"; rec.title = "the active camera (the cut list)";
      tile.append(rec);
    }
    tilesEl.append(tile);
    const data = last?.tiles.find((x) => x.camera === cam);
    if (data && last) drawTile(canvas, data, last.width, last.height);
    tile.addEventListener("click", () => post({ type: "cut", camera: cam }));
  }
  tilesEl.dataset.active = last?.active ?? "";
  tilesEl.dataset.time = last ? last.time.toFixed(3) : "";
}

function showTime(t: number): void {
  if (document.activeElement !== slider) slider.value = String(t);
  label.textContent = `t = ${t.toFixed(2)} s`;
}

slider.addEventListener("input", () => { const t = Number(slider.value); showTime(t); post({ type: "time", time: t }); });
document.getElementById("reset")!.addEventListener("click", () => post({ type: "reset" }));
new ResizeObserver(() => { askSize(); render(); }).observe(tilesEl);

window.addEventListener("message", (ev: MessageEvent<DirectorToWebview>) => {
  const m = ev.data;
  switch (m.type) {
    case "scene":
      scene = m.scene;
      slider.max = String(m.scene.duration);
      slider.step = String(m.scene.fps > 0 ? 1 / m.scene.fps : 0.04);
      showTime(m.time);
      askSize();
      render();
      return;
    case "time": showTime(m.time); return;
    case "tiles": last = m; render(); return;
    case "message":
      message.textContent = m.text;
      message.classList.toggle("error", m.error);
      return;
  }
});
post({ type: "ready" });
