// Registers the thesis's editor, director, player and CS tree views (docs/extension.md "Track view",
// "Editor mode", "Director", "Player", "CS tree"): one shared time per document between them and the
// preview, and their commands. extension.ts calls registerViews() once.
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";
import { CsTreeProvider } from "../cstree/tree";
import { DIRECTOR_VIEW_TYPE, DirectorManager } from "../director/panel";
import { dragRequest } from "../editor/preview";
import { PLAYER_VIEW_TYPE, PlayerManager } from "../player/panel";
import type { SceneResult } from "../preview/protocol";
import { TRACK_VIEW_TYPE, TrackViewManager } from "../trackview/panel";
import { applyGesture } from "./edit";
import { ViewHost, revealRange, targetUri } from "./host";
import { SharedTime } from "./time";
import { objectAt } from "../preview/protocol";
import { fetchScene } from "./host";

export interface Views {
  /** What PreviewManager needs: the shared time and the editor mode's drag. */
  preview: { setTime(uri: string, time: number): void; dragObject(uri: string, raw: unknown, scene: SceneResult | null): void };
  /** Called with the preview manager once it exists, so the shared time reaches the previews. */
  attachPreviews(p: { setTime(uri: string, time: number): void }): void;
  /** The server (re)started: refresh what shows its data. */
  serverReady(): void;
  disposables: vscode.Disposable[];
}

export function registerViews(context: vscode.ExtensionContext, client: () => LanguageClient | undefined,
  log: vscode.OutputChannel, fddc: ViewHost["fddc"]): Views {
  const time = new SharedTime();
  const host: ViewHost = { context, client, time, log, fddc };
  const tracks = new TrackViewManager(host);
  const director = new DirectorManager(host);
  const player = new PlayerManager(host);
  const tree = new CsTreeProvider(host);
  let previews: { setTime(uri: string, time: number): void } | undefined;
  const reg = vscode.commands.registerCommand;
  const disposables: vscode.Disposable[] = [
    tracks, director, player, tree,
    time.onChange((uri, t, source) => { if (source !== "preview") previews?.setTime(uri, t); }),
    vscode.window.registerTreeDataProvider("fdd.csTree", tree),
    // The panels come back after a reload (Developer: Reload Window), as the preview does.
    vscode.window.registerWebviewPanelSerializer(TRACK_VIEW_TYPE, tracks),
    vscode.window.registerWebviewPanelSerializer(DIRECTOR_VIEW_TYPE, director),
    vscode.window.registerWebviewPanelSerializer(PLAYER_VIEW_TYPE, player),
    reg("fdd.openTrackView", (arg?: unknown) => { const u = targetUri(arg); if (u) tracks.open(u); }),
    reg("fdd.openDirector", (arg?: unknown) => { const u = targetUri(arg); if (u) director.open(u); }),
    reg("fdd.resetCuts", async (arg?: unknown) => { const u = targetUri(arg); if (u) await director.resetCuts(u); }),
    reg("fdd.openPlayer", () => player.open()),
    // The editor's "insert key at current time": AddAT for the object whose declaration holds the cursor.
    reg("fdd.insertKey", async () => {
      const editor = vscode.window.activeTextEditor;
      if (editor?.document.languageId !== "fdd") { void vscode.window.showErrorMessage("FDD: put the cursor in an object's declaration."); return; }
      const uri = editor.document.uri.toString();
      let scene;
      try { scene = await fetchScene(host, uri); } catch (e) { void vscode.window.showErrorMessage(`FDD: ${(e as Error).message}`); return; }
      const p = editor.selection.active;
      const o = objectAt({ ...scene, objects: scene.objects.filter((x) => x.range !== null) } as unknown as SceneResult,
        { line: p.line, character: p.character });
      if (!o) { void vscode.window.showErrorMessage("FDD: the cursor is in no object's declaration."); return; }
      await applyGesture(client(), uri, { op: "addState", object: o.name, time: time.get(uri) }, log);
    }),
    reg("fdd.csTree.refresh", () => tree.refresh()),
    reg("fdd.csTree.reveal", (uri: string, range: Parameters<typeof revealRange>[2]) => revealRange(host, uri, range)),
  ];
  return {
    preview: {
      setTime: (uri, t) => time.set(uri, t, "preview"),
      dragObject: (uri, raw, scene) => {
        let req;
        try { req = dragRequest(raw, scene); } catch (e) {
          void vscode.window.showWarningMessage(`FDD: ${(e as Error).message}`);
          return;
        }
        void applyGesture(client(), uri, { op: "drag", ...req }, log);
      },
    },
    attachPreviews: (p) => { previews = p; },
    serverReady: () => { void tree.refresh(); },
    disposables,
  };
}
