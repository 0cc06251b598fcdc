// The preview's host side, free of VS Code: it answers the webview's messages with the server's
// fdd/scene and fdd/frames (docs/lsp.md), follows edits (debounced), keeps the last good scene on
// screen while the text has errors, and maps clicks and cursor moves between objects and text.
// panel.ts wires it to a WebviewPanel, the language client and the editor.
import {
  FramesParams, FramesResult, LspPosition, LspRange, SceneResult, ToWebview, ViewRequest,
  objectAt, parseToHost,
} from "./protocol";

export interface ControllerDeps {
  uri: string;
  request<T>(method: "fdd/scene" | "fdd/frames", params: unknown): Promise<T>;
  post(msg: ToWebview): void;
  reveal(range: LspRange): void;
  onTime(time: number, playing: boolean): void;
  /** Timers, injected so tests run without waiting. */
  setTimer(fn: () => void, ms: number): unknown;
  clearTimer(handle: unknown): void;
  debounceMs: number;
  log(message: string): void;
}

type Purpose = "run" | "single";

export class PreviewController {
  scene: SceneResult | null = null;
  /** True once frames of an error-free version have been shown: from then on a broken version keeps them. */
  hasGood = false;
  private lastRun: { seq: number; view: ViewRequest } | null = null;
  private timer: unknown = null;
  private inFlight: Record<Purpose, boolean> = { run: false, single: false };
  private pending: Record<Purpose, { seq: number; view: ViewRequest; fromEdit: boolean } | null> = { run: null, single: null };
  private disposed = false;

  constructor(private readonly deps: ControllerDeps) {}

  dispose(): void {
    this.disposed = true;
    if (this.timer !== null) this.deps.clearTimer(this.timer);
  }

  /** A message from the webview. Malformed ones are logged and dropped (the webview is not trusted). */
  async handle(raw: unknown): Promise<void> {
    let msg;
    try {
      msg = parseToHost(raw);
    } catch (e) {
      this.deps.log(String((e as Error).message));
      return;
    }
    switch (msg.type) {
      case "ready":
        await this.refreshScene();
        return;
      case "view":
        if (msg.view.purpose === "run") this.lastRun = { seq: msg.seq, view: msg.view };
        await this.fetch(msg.seq, msg.view, false);
        return;
      case "select": {
        const o = this.scene?.objects.find((x) => x.id === msg.object);
        if (o) this.deps.reveal(o.nameRange);
        else this.deps.log(`preview: no object with id ${msg.object} in the current scene`);
        return;
      }
      case "time":
        this.deps.onTime(msg.time, msg.playing);
        return;
    }
  }

  /** The followed document changed: ask again after the debounce delay (a burst of keys asks once). */
  documentChanged(): void {
    if (this.timer !== null) this.deps.clearTimer(this.timer);
    this.timer = this.deps.setTimer(() => {
      this.timer = null;
      void this.refresh();
    }, this.deps.debounceMs);
  }

  /** The text cursor moved: highlight the object whose declaration holds it. */
  cursorMoved(p: LspPosition): void {
    if (!this.scene) return;
    const o = objectAt(this.scene, p);
    this.deps.post({ type: "highlight", object: o ? o.id : null });
  }

  async refresh(): Promise<void> {
    const ok = await this.refreshScene();
    if (ok && this.lastRun) await this.fetch(this.lastRun.seq, this.lastRun.view, true);
  }

  private async refreshScene(): Promise<boolean> {
    let scene: SceneResult;
    try {
      scene = await this.deps.request<SceneResult>("fdd/scene", { textDocument: { uri: this.deps.uri } });
    } catch (e) {
      this.fail(e);
      return false;
    }
    if (this.disposed) return false;
    this.scene = scene;
    this.deps.post({ type: "scene", scene });
    this.deps.post({ type: "status", errors: scene.errors, warnings: scene.warnings,
      stale: scene.errors > 0 && this.hasGood, message: null });
    return true;
  }

  private fail(e: unknown): void {
    const message = e instanceof Error ? e.message : String(e);
    this.deps.log(`preview: ${message}`);
    if (this.disposed) return;
    this.deps.post({ type: "status", errors: this.scene?.errors ?? 0, warnings: this.scene?.warnings ?? 0,
      stale: true, message });
  }

  /** One fdd/frames request per purpose at a time; a newer request while one runs replaces the waiting one. */
  private async fetch(seq: number, view: ViewRequest, fromEdit: boolean): Promise<void> {
    const purpose = view.purpose;
    if (this.inFlight[purpose]) {
      this.pending[purpose] = { seq, view, fromEdit };
      return;
    }
    this.inFlight[purpose] = true;
    try {
      const params: FramesParams = {
        textDocument: { uri: this.deps.uri }, start: view.start, end: view.end, count: view.count,
        width: view.width, height: view.height, camera: view.camera, options: { ...view.options, controls: true },
        focus: view.focus,
      };
      const result = await this.deps.request<FramesResult>("fdd/frames", params);
      if (this.disposed) return;
      const errors = this.scene?.errors ?? 0;
      // An edit that broke the text keeps the last good scene on screen (never a blank or half scene);
      // a view change (camera, size, toggles) always shows what the server drew.
      if (fromEdit && errors > 0 && this.hasGood) {
        this.deps.post({ type: "status", errors, warnings: this.scene?.warnings ?? 0, stale: true, message: null });
      } else {
        if (errors === 0 && purpose === "run") this.hasGood = true;
        this.deps.post({ type: "frames", seq, purpose, result, errors });
      }
    } catch (e) {
      this.fail(e);
    } finally {
      this.inFlight[purpose] = false;
      const next = this.pending[purpose];
      this.pending[purpose] = null;
      if (next && !this.disposed) await this.fetch(next.seq, next.view, next.fromEdit);
    }
  }
}
