// End-to-end checks of the thesis's views (docs/extension.md "Track view", "Editor mode", "Director",
// "Player"), run by run.mjs against the real server (fdd/edit lives there): every gesture must change
// the .fdd text through fdd/edit, Ctrl+Z must undo it, the preview must follow.
//   trackview: drag a state bar -> the text and the preview change; Ctrl+Z restores the text
//   editor:    Ctrl+drag the ball in the free view at t -> a new state at t in the text (AddAT); with a
//              scene camera, Ctrl+drag of the z handle -> only the state's z changes; Ctrl+Shift+drag
//              -> `d rotate((0, 0, ±1), …)`; FDD: Focus moves the grid to the ball's CS
//   director:  click a camera's tile -> `cut t NAME`; scrubbing moves the recording mark with the cut list;
//              Reset cuts removes them all and one Ctrl+Z brings them all back
//   viewreload: the track view, director and player panels come back after Developer: Reload Window,
//              with the server started 8 s after the reload (the panels ask before it runs)
//   player:    a .fddfilm (unpacked by fddc film unpack) plays at its fps
//   cstree:    the explorer's CS tree lists the ambient light and the objects; a click shows the text
import { execFileSync } from "node:child_process";
import { mkdirSync, rmSync, writeFileSync } from "node:fs";
import * as path from "node:path";

export const VIEW_CHECKS = ["trackview", "editor", "director", "player", "cstree", "viewreload"];

export const TRACKS_FDD = `# The track view's, the director's and the editor mode's end-to-end scene.
scene {
  duration 4
  fps 25
  size 320 240
}

sphere ball radius 0.5 {
  track {
    at 0 .. 1: p (0, 0, 0.5)
    at 2 .. 3: p (2, 0, 0.5)
  }
}

plane floor size 10 10
light lamp at (0, -5, 6)
camera front distance 2 at (0, -9, 2) {
  track {
    at 0: l floor target
  }
}
camera side distance 2 at (9, 0, 2) {
  track {
    at 0: l floor target
  }
}
cut 0 front
`;

/** Writes the views' files into the workspace: tracks.fdd, and for the player a three-frame .fddfilm
 * rendered and packed with the project's fddc (a couple of seconds). */
export function prepareViews(ws, root, venv, checks) {
  writeFileSync(path.join(ws, "tracks.fdd"), TRACKS_FDD);
  if (checks.includes("player")) {
    const frames = path.join(ws, "renders", "hops");
    mkdirSync(frames, { recursive: true });
    const fddc = path.join(venv, "bin", "fddc");
    execFileSync(fddc, ["render", path.join(root, "examples", "bouncing_ball.fdd"), "--frames", "0:2:3", "-o", `${frames}/%04d.png`,
      "--size", "80x60", "--spp", "1", "--shading", "wireframe"], { stdio: ["ignore", "ignore", "inherit"] });
    // packed as a user does it: `fddc film pack` at 10 frames per second
    execFileSync(fddc, ["film", "pack", frames, "-o", path.join(ws, "hops.fddfilm"), "--fps", "10"],
    { stdio: ["ignore", "ignore", "inherit"] });
  }
}

export async function viewChecks(h) {
  const { page, check, snap, waitFor, openFile, runCommand, frameWith, serverReady, canvasStats, gotoLine, CHECKS } = h;
  // Monaco draws spaces as no-break spaces.
  const editorText = async () => (await h.editorText()).replace(/\u00a0/g, " ");
  const near = (a, b, tol = 0.05) => Math.abs(a - b) <= tol;
  let cursorTime = null; // the shared time the ruler click set (a frame near 1.6 s)
  const has = (c) => CHECKS.includes(c);
  if (!VIEW_CHECKS.some(has)) return;
  const previewFrame = () => frameWith("#view");
  const tracksFrame = () => frameWith("#tracks .row");
  const previewLabel = async () => (await previewFrame()).locator("#time-label").innerText();

  /** Focuses the text editor with its first line at the top (editorText reads the visible lines). */
  async function focusText() {
    await page.locator('.tab:has-text("tracks.fdd")').first().click();
    await gotoLine(1, 1);
  }
  /** One Ctrl+Z in the scene's editor, until its text matches `re` (none when it already does: an
   * earlier undo took both steps). A key that never reached the editor (the focus elsewhere: the
   * text still as before after 8 s) is sent again; a text that changed otherwise fails, so an undo
   * is never sent on top of one that took effect. */
  async function undoTo(what, re) {
    for (let i = 0; ; i++) {
      const before = await editorText();
      if (re.test(before)) return;
      await focusText();
      await page.keyboard.press("Control+Z");
      try {
        await waitFor(what, async () => re.test(await editorText()), 8000);
        return;
      } catch (e) {
        const now = await editorText();
        if (re.test(now)) return;
        if (i >= 3 || now !== before) throw e;
      }
    }
  }
  /** Drags from (x, y) by dx (and dy) in steps, with the modifier held if any. */
  async function dragBy(x, y, dx, dy = 0, modifier = null) {
    if (modifier) await page.keyboard.down(modifier);
    await page.mouse.move(x, y);
    await page.mouse.down();
    for (let i = 1; i <= 8; i++) await page.mouse.move(x + (dx * i) / 8, y + (dy * i) / 8);
    await page.mouse.up();
    if (modifier) await page.keyboard.up(modifier);
  }
  /** The x of time t on a lane of the track view (its axis: 8 px margins). */
  async function laneX(frameEl, selector, t, duration) {
    const box = await frameEl.locator(selector).first().boundingBox();
    return box.x + 8 + ((box.width - 16) * t) / duration;
  }

  if (has("trackview") || has("editor") || has("director")) {
    await check("the track view opens beside the preview with a row per object and the cut list", async () => {
      await openFile("tracks.fdd");
      await serverReady();
      await runCommand("FDD: Open Preview to the Side");
      await waitFor("a drawn preview", async () => (await canvasStats()).ink > 300, 30000);
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await runCommand("FDD: Open Track View");
      const f = await tracksFrame();
      await f.locator('.row[data-object="ball"][data-track="at"] .state[data-index="1"]').waitFor({ timeout: 30000 });
      const names = await f.locator(".row .name").allInnerTexts();
      for (const n of ["ball", "floor", "front", "side", "cuts"]) if (!names.includes(n)) throw new Error(`no row '${n}' (rows: ${names.join(", ")})`);
      if ((await f.locator(".cut").count()) !== 1) throw new Error("the cut list row does not show the one cut");
      // The cursor is the shared time: a click on the ruler near 1.6 s moves the preview's time there.
      await page.mouse.click(await laneX(f, ".ruler-lane", 1.6, 4), (await f.locator(".ruler-lane").boundingBox()).y + 10);
      await waitFor("the preview at the track view's time", async () => {
        const t = Number((await f.locator("#tracks").getAttribute("data-time")) ?? "NaN");
        if (!near(t, 1.6) || !(await previewLabel()).startsWith(`${t.toFixed(2)} /`)) return false;
        cursorTime = t;
        return true;
      });
      await snap("trackview");
    });
  }

  if (has("trackview")) {
    await check("dragging a state bar moves the state in the text and the preview follows; Ctrl+Z restores it", async () => {
      await focusText();
      const f = await tracksFrame();
      const before = await canvasStats();
      const bar = f.locator('.row[data-object="ball"][data-track="at"] .state[data-index="1"]');
      const box = await bar.boundingBox();
      const lane = await f.locator('.row[data-object="ball"] .lane').first().boundingBox();
      const pxPerS = (lane.width - 16) / 4;
      await dragBy(box.x + box.width / 2, box.y + box.height / 2, 0.6 * pxPerS);
      await waitFor("the state moved by about 0.6 s in the text (snapped to frames, same length)", async () => {
        const m = /at ([\d.]+) \.\. ([\d.]+): p \(2, 0, 0\.5\)/.exec(await editorText());
        return m && near(Number(m[1]), 2.6) && near(Number(m[2]) - Number(m[1]), 1, 1e-6);
      });
      // At 1.5 s the ball is on its way between the states: moving the second one changes where.
      await waitFor("the preview redrawn", async () => { const s = await canvasStats(); return s.ink > 300 && s.hash !== before.hash; });
      await waitFor("the bar redrawn near 2.6", async () => near(Number(await bar.getAttribute("data-ta")), 2.6));
      await snap("trackview-dragged");
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await focusText();
      await page.keyboard.press("Control+Z");
      await waitFor("the text back at 2 .. 3", async () => /at 2 \.\. 3: p \(2, 0, 0\.5\)/.test(await editorText()));
      await waitFor("the bar back at 2", async () => (await bar.getAttribute("data-ta")) === "2");
    });
    await check("an overlapping drag is refused with the server's message and writes nothing", async () => {
      await focusText();
      const f = await tracksFrame();
      const text = await editorText();
      const bar = f.locator('.row[data-object="ball"][data-track="at"] .state[data-index="1"]');
      const box = await bar.boundingBox();
      const lane = await f.locator('.row[data-object="ball"] .lane').first().boundingBox();
      const pxPerS = (lane.width - 16) / 4;
      await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
      await page.mouse.down();
      for (let i = 1; i <= 8; i++) await page.mouse.move(box.x + box.width / 2 - (1.6 * pxPerS * i) / 8, box.y + box.height / 2);
      if (!(await bar.evaluate((e) => e.classList.contains("overlap")))) throw new Error("the overlap is not shown while dragging");
      await page.mouse.up();
      // The live check said "overlaps state 0"; the server's refusal replaces it with the checker's message.
      await waitFor("the server's refusal (E3xx) shown", async () => /E3\d\d/.test(await f.locator("#message.error").innerText()), 45000);
      await page.waitForTimeout(500);
      if ((await editorText()) !== text) throw new Error("a refused gesture changed the text");
      await snap("trackview-refused");
    });
    await check("a double click where there is no state adds one (AddAT); Delete removes it", async () => {
      const f = await tracksFrame();
      const lane = await f.locator('.row[data-object="ball"][data-track="at"] .lane').first().boundingBox();
      await page.mouse.dblclick(await laneX(f, '.row[data-object="ball"][data-track="at"] .lane', 3.6, 4), lane.y + lane.height / 2);
      let added = null;
      await waitFor("a new state near 3.6 holding the ball's place there", async () => {
        const m = /at ([\d.]+): p \(2, 0, 0\.5\)/.exec(await editorText());
        // A narrow lane has ~60 px per second: a few pixels are a few frames.
        if (m && near(Number(m[1]), 3.6, 0.15)) added = m[1];
        return added !== null;
      });
      const key = f.locator('.row[data-object="ball"][data-track="at"] .state[data-index="2"]');
      await waitFor("its bar", async () => (await key.getAttribute("data-ta")) === added);
      await snap("trackview-added");
      await key.click();
      await page.keyboard.press("Delete");
      await waitFor("the added state gone from the text", async () => !(await editorText()).includes(`at ${added}:`));
    });
  }

  if (has("editor")) {
    await check("Ctrl+dragging the ball in the free view at t adds a state at t (AddAT with the dragged place)", async () => {
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await gotoLine(8, 3); // inside `sphere ball`: the preview highlights it
      const pv = await previewFrame();
      await pv.locator("#camera").selectOption("free");
      const red = async () => pv.locator("#view").evaluate((c) => {
        const hi = getComputedStyle(document.body).getPropertyValue("--vscode-charts-red").trim();
        const probe = document.createElement("canvas").getContext("2d");
        probe.fillStyle = hi; probe.fillRect(0, 0, 1, 1);
        const [r, g, b] = probe.getImageData(0, 0, 1, 1).data;
        const { data } = c.getContext("2d").getImageData(0, 0, c.width, c.height);
        let sx = 0, sy = 0, n = 0;
        for (let i = 0; i < data.length; i += 4) {
          if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < 40) { const p = i / 4; sx += p % c.width; sy += Math.floor(p / c.width); n++; }
        }
        if (n < 20) return null;
        // A pixel of the ball's outline nearest the mean of its pixels.
        const dpr = c.width / c.clientWidth, mx = sx / n, my = sy / n;
        let best = null, bd = Infinity;
        for (let i = 0; i < data.length; i += 4) {
          if (Math.abs(data[i] - r) + Math.abs(data[i + 1] - g) + Math.abs(data[i + 2] - b) < 40) {
            const p = i / 4, x = p % c.width, y = Math.floor(p / c.width), d = (x - mx) ** 2 + (y - my) ** 2;
            if (d < bd) { bd = d; best = { x: x / dpr, y: y / dpr }; }
          }
        }
        return best;
      });
      const hit = await waitFor("the ball highlighted in the free view", red, 30000);
      const box = await pv.locator("#view").boundingBox();
      if (cursorTime === null) throw new Error("the track view's check did not set the time");
      if (!(await previewLabel()).startsWith(`${cursorTime.toFixed(2)} /`)) throw new Error(`the preview is at ${await previewLabel()}, not ${cursorTime}`);
      const at = `at ${String(cursorTime)}: p (`;
      await dragBy(box.x + hit.x, box.y + hit.y, 0, -40, "Control");
      await waitFor(`a new state '${at}…' in the text`, async () => (await editorText()).includes(at), 30000);
      await snap("editor-drag");
      await focusText();
      await page.keyboard.press("Control+Z");
      await waitFor("the drag undone", async () => !(await editorText()).includes(at));
    });
    /** The selected object's handles the preview draws (canvas pixels), once they are drawn. */
    const handles = async (pv, other = null) => waitFor("the ball's control crosses drawn", async () => {
      const h = await pv.locator("#view").getAttribute("data-handles");
      return h && h !== other ? JSON.parse(h) : null;
    }, 30000);
    await check("with a scene camera, Ctrl+dragging the ball's z handle changes only the z of its state at t", async () => {
      const pv = await previewFrame();
      await pv.locator("#camera").selectOption("named:front");
      await pv.locator("#time").fill("2.6"); // inside the state `at 2 .. 3: p (2, 0, 0.5)` (a whole frame)
      await waitFor("the preview at 2.6 s", async () => (await previewLabel()).startsWith("2.60 /"));
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await gotoLine(8, 3); // the cursor in `sphere ball`: its control points are shown
      const h = await handles(pv);
      if (!h.tips[2]) throw new Error("no z handle drawn for the front camera");
      const box = await pv.locator("#view").boundingBox();
      // up by 40 px and 25 px sideways: only the motion along z's picture counts
      await dragBy(box.x + h.tips[2][0], box.y + h.tips[2][1], 25, -40, "Control");
      let z = null;
      await waitFor("`at 2 .. 3: p (2, 0, z)` with z above 0.5", async () => {
        const m = /at 2 \.\. 3: p \(2, 0, ([\d.]+)\)/.exec(await editorText());
        if (m && Number(m[1]) > 0.7) z = Number(m[1]);
        return z !== null;
      }, 30000);
      await snap("editor-axis-drag");
      h.after = await handles(pv, JSON.stringify(h)); // redrawn where the ball went
      if (!(h.after.origin[1] < h.origin[1] - 20)) throw new Error(`the ball's origin did not go up on screen (${h.origin} -> ${h.after.origin})`);
    });
    await check("Ctrl+Shift+dragging the z handle a quarter round turns the ball about z: `d rotate` in its state", async () => {
      const pv = await previewFrame();
      const h = await handles(pv);
      const box = await pv.locator("#view").boundingBox();
      const [ox, oy] = h.origin, [tx, ty] = h.tips[2];
      // from the z tip a quarter round the origin, clockwise on screen
      await page.keyboard.down("Shift");
      const [vx, vy] = [tx - ox, ty - oy]; // turned a quarter clockwise (y down): (-vy, vx)
      await dragBy(box.x + tx, box.y + ty, ox - vy - tx, oy + vx - ty, "Control");
      await page.keyboard.up("Shift");
      await waitFor("`d rotate((0, 0, ±1), angle)` in the state at 2 .. 3", async () =>
        /at 2 \.\. 3: p \(2, 0, [\d.]+\) d rotate\(\(0, 0, -?1\), [\d.]+\)/.test(await editorText()), 30000);
      await snap("editor-rotate");
      // one undo step at a time: a second Ctrl+Z sent before the first edit is applied can be lost,
      // and so can one sent while the preview, redrawn after the first, holds the focus
      // the state ends there: at the line's end or at the world-position inlay hint (`→ (x, y, z)`),
      // which the server sends a moment after the text changes (a fresh-clone run timed out on a
      // text that was right, its hint already drawn)
      await undoTo("the rotation undone", /at 2 \.\. 3: p \(2, 0, [\d.]+\)(?=\s*(→|$))/m);
      await undoTo("both gestures undone", /at 2 \.\. 3: p \(2, 0, 0\.5\)(?=\s*(→|$))/m);
    });
    await check("FDD: Focus draws the grid in the ball's CS; FDD: Unfocus puts it back", async () => {
      const pv = await previewFrame();
      await pv.locator("#camera").selectOption("named:side");
      await waitFor("the side view", async () => (await pv.locator("#view").getAttribute("data-camera")) === "side");
      await page.waitForTimeout(500);
      const before = await canvasStats();
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await gotoLine(8, 3);
      await runCommand("FDD: Focus (Grid to the Object's CS)");
      await waitFor("the preview focused on the ball", async () => (await pv.locator("#view").getAttribute("data-focus")) === "ball");
      await waitFor("the grid moved (a different picture)", async () => { const s = await canvasStats(); return s.ink > 300 && s.hash !== before.hash; });
      if (!/focus: ball/.test(await pv.locator("#focus").innerText())) throw new Error("the bar does not say what is focused");
      await snap("editor-focus");
      await runCommand("FDD: Unfocus");
      await waitFor("the focus gone", async () => (await pv.locator("#view").getAttribute("data-focus")) === "");
    });
  }

  if (has("director")) {
    await check("director: the active camera has the recording mark; a tile click writes `cut t NAME`; the mark follows", async () => {
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      await runCommand("FDD: Open Director");
      const d = await frameWith("#tiles");
      await d.locator('.tile[data-camera="side"]').waitFor({ timeout: 30000 });
      await d.locator('.tile.recording[data-camera="front"]').waitFor({ timeout: 30000 });
      await d.locator("#time").fill("2");
      await waitFor("the director at 2 s", async () => (await d.locator("#tiles").getAttribute("data-time")) === "2.000");
      await d.locator('.tile[data-camera="side"]').click();
      await waitFor("`cut 2 side` in the text", async () => /^cut 2 side$/m.test(await editorText()), 30000);
      await d.locator('.tile.recording[data-camera="side"]').waitFor({ timeout: 30000 });
      await snap("director-cut");
      await d.locator("#time").fill("1");
      await d.locator('.tile.recording[data-camera="front"]').waitFor({ timeout: 30000 });
      await d.locator("#time").fill("3");
      await d.locator('.tile.recording[data-camera="side"]').waitFor({ timeout: 30000 });
      await d.locator("#reset").click();
      await waitFor("the cut list reset", async () => !/^cut /m.test(await editorText()), 30000);
      // one edit: one Ctrl+Z brings every cut back
      await focusText();
      await page.keyboard.press("Control+Z");
      await waitFor("both cuts back after one Ctrl+Z", async () => {
        const t = await editorText();
        return /^cut 0 front$/m.test(t) && /^cut 2 side$/m.test(t);
      });
    });
  }

  if (has("player")) {
    await check("player: the workspace's films listed; a .fddfilm plays at its fps with a slider", async () => {
      await runCommand("FDD: Open Player");
      // The frame is found again at every step: the webview is made again when its tab is shown again.
      const player = () => frameWith("#films");
      await waitFor("the .fddfilm and the frame folder listed, and the film clicked", async () => {
        const p = await player();
        const film = p.locator('.film[data-kind="fddfilm"]').first();
        if ((await film.count()) < 1 || (await p.locator('.film[data-kind="frames"]').count()) < 1) return false;
        // the pointer off the tabs: a tab's hover (its file's path) left open covers the list's first row
        await page.mouse.move(24, 600);
        await film.click({ timeout: 5000 });
        return true;
      }, 60000);
      const frameLabel = async () => (await player()).locator("#frame-label").innerText();
      await waitFor("the film's frames at 10 fps", async () => /frame \d \/ 3 at 10\.00 fps/.test(await frameLabel()), 60000);
      await waitFor("a decoded frame", async () => (await player()).locator("#picture").evaluate((i) => i.complete && i.naturalWidth === 80));
      await waitFor("the slider set to the last frame", async () => { await (await player()).locator("#frame").fill("2", { timeout: 5000 }); return true; });
      await waitFor("frame 3 shown", async () => /frame 3 \/ 3/.test(await frameLabel()));
      await snap("player");
      // Developer: Reload Webviews makes the webview again: it plays the same film from the same frame,
      // paused as it was (the panel's current film, the webview's state).
      await (await player()).evaluate(() => { window.fddOldFrame = true; });
      await runCommand("Developer: Reload Webviews");
      await waitFor("frame 3 of the same film in the webview made again", async () => {
        const p = await player();
        if (await p.evaluate(() => window.fddOldFrame === true)) return false;
        return /hops\.fddfilm: frame 3 \/ 3 at 10\.00 fps/.test(await p.locator("#frame-label").innerText())
          && (await p.locator("#play").innerText()) === "▶";
      }, 60000);
      await page.mouse.move(24, 600);
    });
  }

  if (has("cstree")) {
    await check("the CS tree in the explorer: ambient light, the objects, a click shows the declaration", async () => {
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      const pane = page.locator('.pane:has(.pane-header:has-text("FDD CS Tree"))');
      const header = pane.locator(".pane-header").first();
      if ((await header.getAttribute("aria-expanded")) !== "true") await header.click();
      await pane.locator('.monaco-list-row:has-text("ambient light")').first().waitFor({ timeout: 30000 });
      // The pane is short and its list virtual: check the rows at its top (the ball with its keys).
      await pane.locator('.monaco-list-row:has-text("at 0..1")').first().waitFor();
      await pane.locator('.monaco-list-row:has-text("sphere")').first().click();
      await waitFor("the cursor on `sphere ball`", async () => /Ln 8,/.test(await page.locator("#status\\.editor\\.selection").innerText()));
      await snap("cstree");
    });
  }

  if (has("viewreload")) {
    await check("the track view, the director and the player come back after a window reload (serializers)", async () => {
      await page.locator('.tab:has-text("tracks.fdd")').first().click();
      for (const cmd of ["FDD: Open Track View", "FDD: Open Director"]) {
        await page.locator('.tab:has-text("tracks.fdd")').first().click();
        await runCommand(cmd);
      }
      await runCommand("FDD: Open Player");
      for (const t of ["Tracks tracks.fdd", "Director tracks.fdd", "FDD Player"]) await page.locator(`.tab:has-text("${t}")`).first().waitFor();
      writeFileSync(h.slowServerMark, ""); // the server starts 8 s after the reload (run.mjs)
      await runCommand("Developer: Reload Window");
      await page.waitForTimeout(1000);
      await page.locator(".monaco-workbench").waitFor({ timeout: 60000 });
      for (const [tab, sel] of [["Tracks tracks.fdd", '#tracks .row[data-object="ball"]'], ["Director tracks.fdd", ".tile"],
        ["FDD Player", ".film"]]) {
        const t = page.locator(`.tab:has-text("${tab}")`).first();
        await t.waitFor({ timeout: 120000 });
        await t.click();
        await (await frameWith(sel, 120000)).locator(sel).first().waitFor({ timeout: 60000 });
      }
      // the player plays the film it played before the reload, from the same frame (the player check's)
      if (has("player")) {
        await waitFor("the player's film and frame back after the reload", async () =>
          /hops\.fddfilm: frame 3 \/ 3 at 10\.00 fps/.test(await (await frameWith("#films")).locator("#frame-label").innerText()), 60000);
      }
      await snap("views-reloaded");
      rmSync(h.slowServerMark, { force: true });
    });
  }
}
