// The track view's VS Code side: one panel per document beside the preview, fed with fdd/scene after
// every settled edit and with the shared time; each finished gesture is one fdd/edit, applied as one
// WorkspaceEdit (views/edit.ts).
import * as vscode from "vscode";
import { applyGesture } from "../views/edit";
import { ViewHost, fetchScene, fileName, onDocumentSettled, openBesidePreview, panelHtml, restorePanel, revealRange } from "../views/host";
import type { ModelScene } from "../views/scene";
import { TrackToWebview, parseTrackToHost } from "./messages";

export const TRACK_VIEW_TYPE = "fdd.trackView";

export class TrackViewManager implements vscode.WebviewPanelSerializer, vscode.Disposable {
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
    openBesidePreview(this.panels, this.host, uri, TRACK_VIEW_TYPE, "Tracks", (p, u) => this.attach(p, u));
  }

  async deserializeWebviewPanel(panel: vscode.WebviewPanel, state: unknown): Promise<void> {
    restorePanel(this.panels, this.host, panel, state, "Tracks", (p, u) => this.attach(p, u));
  }

  private attach(panel: vscode.WebviewPanel, uri: string): void {
    const post = (m: TrackToWebview) => { void panel.webview.postMessage(m); };
    let scene: ModelScene | null = null;
    const refresh = async () => {
      try {
        scene = await fetchScene(this.host, uri);
        post({ type: "scene", scene });
        post({ type: "time", time: this.host.time.get(uri) });
      } catch (e) {
        post({ type: "message", text: (e as Error).message, error: true });
      }
    };
    const subs = [
      onDocumentSettled(uri, 150, () => void refresh()),
      this.host.time.onChange((u, t, source) => { if (u === uri && source !== "tracks") post({ type: "time", time: t }); }),
    ];
    panel.webview.html = panelHtml(this.host, panel.webview, "trackview.js", `Tracks ${fileName(uri)}`,
      `<div class="bar"><span id="time-label">t = 0.00 s</span><span id="message"></span></div>
<div id="tracks" tabindex="0" aria-label="Tracks"></div>`, uri);
    panel.webview.onDidReceiveMessage(async (raw: unknown) => {
      let m;
      try { m = parseTrackToHost(raw); } catch (e) { this.host.log.appendLine((e as Error).message); return; }
      switch (m.type) {
        case "ready": await refresh(); return;
        case "time": this.host.time.set(uri, m.time, "tracks"); return;
        case "edit": {
          const r = await applyGesture(this.host.client(), uri, m.op, this.host.log);
          if (!r.ok) post({ type: "message", text: r.message, error: true });
          else post({ type: "message", text: "", error: false });
          return;
        }
        case "reveal": {
          const o = scene?.objects.find((x) => x.name === m.object);
          const s = o ? (m.track === "at" ? o.track : o.surface)[m.index] : undefined;
          if (s?.range) await revealRange(this.host, uri, s.range);
          return;
        }
        case "revealCut": {
          const c = scene?.cuts.find((x) => Math.abs(x.time - m.time) < 1e-9);
          if (c?.range) await revealRange(this.host, uri, c.range);
          return;
        }
      }
    });
    this.refreshers.set(uri, refresh);
    panel.onDidDispose(() => { this.panels.delete(uri); this.refreshers.delete(uri); for (const s of subs) s.dispose(); });
  }
}
