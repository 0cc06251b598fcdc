// The director (the thesis's D.1.2): one tile per named camera showing its view at the shared time,
// the camera the cut list makes active marked with a red recording mark; a click on a tile writes
// `cut t NAME` through fdd/edit's addCut (replacing a cut at t); "Reset Cut List" removes every cut
// in one edit (clearCuts).
import * as vscode from "vscode";
import { applyGesture } from "../views/edit";
import { ViewHost, fetchScene, fileName, onDocumentSettled, openBesidePreview, panelHtml, restorePanel } from "../views/host";
import type { ModelScene } from "../views/scene";
import { DirectorToWebview, parseDirectorToHost } from "./messages";

export const DIRECTOR_VIEW_TYPE = "fdd.director";

interface FramesReply { frames: { time: number; camera: string | null; lines: { object: number; role?: string; points: number[] }[] }[] }

export class DirectorManager implements vscode.WebviewPanelSerializer, vscode.Disposable {
  private readonly panels = new Map<string, vscode.WebviewPanel>();
  /** Each open panel's refresh: the server (re)started after the panel asked for its scene (a window
   * reload restores the panel before the server runs), so it asks again (serverReady). */
  private readonly refreshers = new Map<string, () => Promise<void>>();

  constructor(private readonly host: ViewHost) {}

  dispose(): void {
    for (const p of this.panels.values()) p.dispose();
  }

  /** Asks the server again for every open panel's scene. */
  refreshAll(): void {
    for (const r of this.refreshers.values()) void r();
  }

  open(uri: string): void {
    openBesidePreview(this.panels, this.host, uri, DIRECTOR_VIEW_TYPE, "Director", (p, u) => this.attach(p, u));
  }

  async deserializeWebviewPanel(panel: vscode.WebviewPanel, state: unknown): Promise<void> {
    restorePanel(this.panels, this.host, panel, state, "Director", (p, u) => this.attach(p, u));
  }

  private attach(panel: vscode.WebviewPanel, uri: string): void {
    const post = (m: DirectorToWebview) => { void panel.webview.postMessage(m); };
    let scene: ModelScene | null = null;
    let tile = { width: 160, height: 120 };
    // One round of tile requests at a time; a newer time or size while one runs is done after it.
    let busy = false, again = false;
    const draw = async () => {
      if (busy) { again = true; return; }
      busy = true;
      try {
        do {
          again = false;
          if (!scene) break;
          const t = this.host.time.get(uri);
          const c = this.host.client();
          if (!c || !c.isRunning()) throw new Error("the FDD language server is not running");
          const frames = (camera: unknown, w: number, h: number) => c.sendRequest<FramesReply>("fdd/frames", {
            textDocument: { uri }, start: t, end: t, count: 1, width: w, height: h, camera,
            options: { grid: true, keys: false, axes: false, traces: false, bounds: false } });
          const active = scene.cameras.length ? (await frames({ kind: "active" }, 8, 8)).frames[0]?.camera ?? null : null;
          const tiles: { camera: string; lines: { object: number; role?: string; points: number[] }[] }[] = [];
          for (const cam of scene.cameras) {
            const r = await frames({ kind: "named", name: cam }, tile.width, tile.height);
            tiles.push({ camera: cam, lines: r.frames[0]?.lines ?? [] });
          }
          post({ type: "tiles", time: t, active, width: tile.width, height: tile.height, tiles });
        } while (again);
      } catch (e) {
        post({ type: "message", text: (e as Error).message, error: true });
      } finally {
        busy = false;
      }
    };
    const refresh = async () => {
      try {
        scene = await fetchScene(this.host, uri);
        post({ type: "scene", scene, time: this.host.time.get(uri) });
        await draw();
      } catch (e) {
        post({ type: "message", text: (e as Error).message, error: true });
      }
    };
    const subs = [
      onDocumentSettled(uri, 150, () => void refresh()),
      this.host.time.onChange((u, _t, source) => {
        if (u !== uri) return;
        if (source !== "director") post({ type: "time", time: this.host.time.get(uri) });
        void draw();
      }),
    ];
    panel.webview.html = panelHtml(this.host, panel.webview, "director.js", `Director ${fileName(uri)}`,
      `<div class="bar"><input id="time" type="range" min="0" max="0" step="0.04" value="0" aria-label="Scene time">
<span id="time-label">t = 0.00 s</span><button id="reset" title="Remove every cut">Reset cuts</button><span id="message"></span></div>
<div id="tiles" aria-label="Cameras"></div>`, uri);
    panel.webview.onDidReceiveMessage(async (raw: unknown) => {
      let m;
      try { m = parseDirectorToHost(raw); } catch (e) { this.host.log.appendLine((e as Error).message); return; }
      switch (m.type) {
        case "ready": await refresh(); return;
        case "size":
          tile = { width: m.width, height: m.height };
          await draw();
          return;
        case "time": this.host.time.set(uri, m.time, "director"); return;
        case "cut": {
          const fps = scene && scene.fps > 0 ? scene.fps : 25;
          // The cut goes on the frame the time shows (a film starts a frame's picture there).
          const t = Math.round(Math.round(this.host.time.get(uri) * fps) / fps * 1e6) / 1e6;
          const r = await applyGesture(this.host.client(), uri, { op: "addCut", time: t, camera: m.camera }, this.host.log);
          post({ type: "message", text: r.ok ? `cut ${t} ${m.camera}` : r.message, error: !r.ok });
          return;
        }
        case "reset": await this.resetCuts(uri); return;
      }
    });
    this.refreshers.set(uri, refresh);
    panel.onDidDispose(() => { this.panels.delete(uri); this.refreshers.delete(uri); for (const s of subs) s.dispose(); });
  }

  /** Removes every cut in one fdd/edit clearCuts: one WorkspaceEdit, so one Ctrl+Z brings them all back. */
  async resetCuts(uri: string): Promise<void> {
    await applyGesture(this.host.client(), uri, { op: "clearCuts" }, this.host.log);
  }
}
