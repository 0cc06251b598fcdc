// The player: a panel listing the rendered films of the workspace and of Render Film's output folder
// (the extension's storage), playing one at its fps with a slider. A .fddfilm is unpacked once with
// `fddc film unpack` into a cache folder under the extension's storage; a GIF plays as the browser
// plays it (its own frame delays).
import * as crypto from "crypto";
import * as fs from "fs";
import * as path from "path";
import * as vscode from "vscode";
import type { Command } from "../discovery";
import { runFddc } from "../fddc";
import { ViewHost, panelHtml, webviewOptions } from "../views/host";
import { Film, findFilms, fpsOfTimes, frameFiles } from "./films";

export const PLAYER_VIEW_TYPE = "fdd.player";

type FromWebview = { type: "ready" } | { type: "refresh" } | { type: "open"; path: string };

export class PlayerManager implements vscode.WebviewPanelSerializer, vscode.Disposable {
  private panel: vscode.WebviewPanel | undefined;
  private films: Film[] = [];
  /** The film last asked to play: a webview made again (Developer: Reload Webviews) plays it again. */
  private current: string | undefined;
  /** Unpacks under way, by cache folder: a second ask for the same film waits for the first. */
  private readonly unpacking = new Map<string, Promise<void>>();
  private readonly subs: vscode.Disposable[] = [];

  constructor(private readonly host: ViewHost) {
    const watcher = vscode.workspace.createFileSystemWatcher("**/*.{gif,fddfilm,png}");
    const soon = () => { if (this.panel) this.list(); };
    this.subs.push(watcher, watcher.onDidCreate(soon), watcher.onDidDelete(soon));
    // Render Film writes into the extension's storage, outside the workspace: watch that folder too, and
    // list again a moment after the last change (a film's frames arrive one by one).
    const films = path.join(this.storage().fsPath, "films");
    fs.mkdirSync(films, { recursive: true });
    let timer: NodeJS.Timeout | undefined;
    try {
      const w = fs.watch(films, { recursive: true }, () => {
        if (timer) clearTimeout(timer);
        timer = setTimeout(soon, 500);
      });
      this.subs.push({ dispose: () => { if (timer) clearTimeout(timer); w.close(); } });
    } catch (e) {
      // Out of inotify watches, say: the player still lists films when opened and on Refresh.
      host.log.appendLine(`player: cannot watch ${films} for new films (${(e as Error).message}); use Refresh`);
    }
  }

  dispose(): void {
    this.panel?.dispose();
    for (const s of this.subs) s.dispose();
  }

  private storage(): vscode.Uri {
    return this.host.context.storageUri ?? this.host.context.globalStorageUri;
  }

  /** Render Film's films (storage/films) and the workspace folders' films. */
  private roots(): { root: string; prefix: string }[] {
    const out = [{ root: path.join(this.storage().fsPath, "films"), prefix: "rendered/" }];
    for (const f of vscode.workspace.workspaceFolders ?? []) if (f.uri.scheme === "file") out.push({ root: f.uri.fsPath, prefix: "" });
    return out;
  }

  open(select?: string): void {
    if (!this.panel) {
      this.attach(vscode.window.createWebviewPanel(PLAYER_VIEW_TYPE, "FDD Player", { viewColumn: vscode.ViewColumn.Beside, preserveFocus: false },
        this.options()), select);
    } else {
      this.panel.reveal();
      this.list(select);
    }
  }

  /** The player after a reload: the same panel, its film list read again, and the film it played (its
   * webview's state) played again from the same frame (one player at a time). */
  async deserializeWebviewPanel(panel: vscode.WebviewPanel, state: unknown): Promise<void> {
    if (this.panel) { panel.dispose(); return; }
    panel.webview.options = this.options();
    const film = (state as { path?: unknown } | undefined)?.path;
    this.attach(panel, typeof film === "string" ? film : undefined);
  }

  private options(): vscode.WebviewOptions & vscode.WebviewPanelOptions {
    return webviewOptions(this.host, [this.storage(), ...(vscode.workspace.workspaceFolders ?? []).map((f) => f.uri)]);
  }

  private attach(panel: vscode.WebviewPanel, select?: string): void {
    this.panel = panel;
    panel.webview.html = panelHtml(this.host, panel.webview, "player.js", "FDD Player",
      `<div class="player"><div id="films" role="listbox" aria-label="Films"></div>
<div class="stage"><div class="bar"><button id="play" title="Play">▶</button><input id="frame" type="range" min="0" max="0" value="0" aria-label="Frame">
<span id="frame-label"></span><button id="refresh" title="List the films again">Refresh</button><span id="message"></span></div>
<div class="screen"><img id="picture" alt=""></div></div></div>`);
    panel.webview.onDidReceiveMessage((m: FromWebview) => void this.handle(m, select));
    panel.onDidDispose(() => { if (this.panel === panel) this.panel = undefined; });
  }

  /** Called after Render Film wrote a film: lists it and plays it when the player is open. */
  added(dir: string): void {
    if (this.panel) this.list(dir);
  }

  /** Lists the films, then plays `select`; `resume` lets a webview made again go on from its frame. */
  private list(select?: string, resume = false): void {
    this.films = [];
    for (const r of this.roots()) {
      if (!fs.existsSync(r.root)) continue;
      for (const f of findFilms(r.root)) this.films.push({ ...f, label: r.prefix + f.label });
    }
    void this.panel?.webview.postMessage({ type: "films", films: this.films.map((f) => ({ path: f.path, label: f.label, kind: f.kind, frames: f.frames })) });
    if (select) void this.play(select, resume);
  }

  private async handle(m: FromWebview, select?: string): Promise<void> {
    if (m?.type === "ready") this.list(this.current ?? select, true);
    else if (m?.type === "refresh") this.list();
    else if (m?.type === "open" && typeof m.path === "string") await this.play(m.path);
  }

  private async play(p: string, resume = false): Promise<void> {
    const panel = this.panel;
    const film = this.films.find((f) => f.path === p);
    if (!panel) return;
    const say = (text: string) => void panel.webview.postMessage({ type: "message", text, error: true });
    if (!film) { say(`${p} is not among the films listed`); return; }
    this.current = p;
    const uri = (f: string) => panel.webview.asWebviewUri(vscode.Uri.file(f)).toString();
    try {
      if (film.kind === "gif") {
        await panel.webview.postMessage({ type: "play", path: film.path, resume, label: film.label, kind: "gif", frames: [uri(film.path)], fps: 0 });
      } else if (film.kind === "frames") {
        await panel.webview.postMessage({ type: "play", path: film.path, resume, label: film.label, kind: "frames", frames: frameFiles(film.path).map(uri), fps: 25 });
      } else {
        const { dir, fps } = await this.unpack(film.path);
        await panel.webview.postMessage({ type: "play", path: film.path, resume, label: film.label, kind: "fddfilm", frames: frameFiles(dir).map(uri), fps });
      }
    } catch (e) {
      say((e as Error).message);
    }
  }

  /** Unpacks a .fddfilm once per content (the cache folder is named by the file's path, size and time). */
  private async unpack(film: string): Promise<{ dir: string; fps: number }> {
    const fddc = this.host.fddc();
    if ("missing" in fddc) throw new Error(fddc.missing);
    const st = fs.statSync(film);
    const key = crypto.createHash("sha1").update(`${film}\0${st.size}\0${st.mtimeMs}`).digest("hex").slice(0, 16);
    const dir = path.join(this.storage().fsPath, "player-cache", key);
    const cwd = path.dirname(film);
    const info = await runFddc(fddc, ["film", "info", "--json", film], cwd);
    if (info.code !== 0) throw new Error(`fddc film info: ${info.stderr.trim().split("\n").pop() ?? `exit ${info.code}`}`);
    const fps = fpsOfTimes((JSON.parse(info.stdout) as { times: number[] }).times, 25);
    if (!fs.existsSync(path.join(dir, ".done"))) {
      let job = this.unpacking.get(dir);
      if (!job) {
        job = this.unpackInto(fddc, film, dir, cwd).finally(() => this.unpacking.delete(dir));
        this.unpacking.set(dir, job);
      }
      await job;
    }
    return { dir, fps };
  }

  private async unpackInto(fddc: Command, film: string, dir: string, cwd: string): Promise<void> {
    fs.rmSync(dir, { recursive: true, force: true });
    fs.mkdirSync(dir, { recursive: true });
    this.host.log.appendLine(`$ fddc film unpack ${film} -o ${dir}`);
    const r = await runFddc(fddc, ["film", "unpack", film, "-o", dir], cwd);
    if (r.code !== 0) throw new Error(`fddc film unpack: ${r.stderr.trim().split("\n").pop() ?? `exit ${r.code}`}`);
    fs.writeFileSync(path.join(dir, ".done"), "");
  }
}
