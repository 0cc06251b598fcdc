// Registers the thesis's editor, director, player and CS tree views (docs/extension.md "Track view",
// "Editor mode", "Director", "Player", "CS tree"): one shared time per document between them and the
// preview, and their commands. extension.ts calls registerViews() once.
import * as vscode from "vscode";
import type { LanguageClient } from "vscode-languageclient/node";
import { CsTreeProvider } from "../cstree/tree";
import { DIRECTOR_VIEW_TYPE, DirectorManager } from "../director/panel";
import { gestureRequest } from "../editor/preview";
import { PLAYER_VIEW_TYPE, PlayerManager } from "../player/panel";
import type { SceneResult } from "../preview/protocol";
import { TRACK_VIEW_TYPE, TrackViewManager } from "../trackview/panel";
import { applyGesture } from "./edit";
import { ViewHost, revealRange, targetUri } from "./host";
import { SharedTime } from "./time";
import { objectAt } from "../preview/protocol";
import { fetchScene } from "./host";

export interface Views {
  /** What PreviewManager needs: the shared time and the editor mode's gestures. */
  preview: { setTime(uri: string, time: number): void; editObject(uri: string, raw: unknown, scene: SceneResult | null): void };
  /** Called with the preview manager once it exists, so the shared time and Focus reach the previews. */
  attachPreviews(p: Previews): void;
  /** The server (re)started: refresh what shows its data. */
  serverReady(): void;
  disposables: vscode.Disposable[];
}

interface Previews { setTime(uri: string, time: number): void; focus(uri: string, object: string | null): boolean }

export function registerViews(context: vscode.ExtensionContext, client: () => LanguageClient | undefined,
  log: vscode.OutputChannel, fddc: ViewHost["fddc"]): Views {
  const time = new SharedTime();
  const host: ViewHost = { context, client, time, log, fddc };
  const tracks = new TrackViewManager(host);
  const director = new DirectorManager(host);
  const player = new PlayerManager(host);
  const tree = new CsTreeProvider(host);
  let previews: Previews | undefined;
  /** The object whose declaration holds the text cursor of the active .fdd editor (a click on an object
   * in the preview puts the cursor on its name), with its document; null after telling the user why. */
  const objectAtCursor = async (): Promise<{ uri: string; name: string } | null> => {
    const editor = vscode.window.activeTextEditor ?? vscode.window.visibleTextEditors.find((e) => e.document.languageId === "fdd");
    if (editor?.document.languageId !== "fdd") { void vscode.window.showErrorMessage("FDD: put the cursor in an object's declaration."); return null; }
    const uri = editor.document.uri.toString();
    let scene;
    try { scene = await fetchScene(host, uri); } catch (e) { void vscode.window.showErrorMessage(`FDD: ${(e as Error).message}`); return null; }
    const p = editor.selection.active;
    const o = objectAt({ ...scene, objects: scene.objects.filter((x) => x.range !== null) } as unknown as SceneResult,
      { line: p.line, character: p.character });
    if (!o) { void vscode.window.showErrorMessage("FDD: the cursor is in no object's declaration."); return null; }
    return { uri, name: o.name };
  };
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
      const at = await objectAtCursor();
      if (at) await applyGesture(client(), at.uri, { op: "addState", object: at.name, time: time.get(at.uri) }, log);
    }),
    // The thesis's Focus / Unfocus (§3.9, D.1.1): the preview's floor grid moves to the object's CS.
    reg("fdd.focus", async () => {
      const at = await objectAtCursor();
      if (at && !previews?.focus(at.uri, at.name)) void vscode.window.showInformationMessage("FDD: open the preview to see the focus grid.");
    }),
    reg("fdd.unfocus", (arg?: unknown) => { const u = targetUri(arg); if (u) previews?.focus(u, null); }),
    reg("fdd.csTree.refresh", () => tree.refresh()),
    reg("fdd.csTree.reveal", (uri: string, range: Parameters<typeof revealRange>[2]) => revealRange(host, uri, range)),
  ];
  return {
    preview: {
      setTime: (uri, t) => time.set(uri, t, "preview"),
      editObject: (uri, raw, scene) => {
        let req;
        try { req = gestureRequest(raw, scene); } catch (e) {
          void vscode.window.showWarningMessage(`FDD: ${(e as Error).message}`);
          return;
        }
        void applyGesture(client(), uri, req, log);
      },
    },
    attachPreviews: (p) => { previews = p; },
    serverReady: () => { tracks.refreshAll(); director.refreshAll(); void tree.refresh(); },
    disposables,
  };
}
