import assert from "node:assert/strict";
import * as fs from "node:fs";
import * as os from "node:os";
import * as path from "node:path";
import { test } from "node:test";
import * as cam from "../../src/camera";
import { csItems } from "../../src/cstree/items";
import { cutCamera, nxny, tileAt } from "../../src/director/layout";
import { parseDirectorToHost } from "../../src/director/messages";
import { findFilms, fpsOfTimes, frameFiles } from "../../src/player/films";
import { SharedTime } from "../../src/views/time";
import { scene } from "./scene-fixture";

test("NXNY: one tile fills the width at the aspect; more tiles grow columns or rows keeping the bigger tile", () => {
  assert.deepEqual(nxny(1, 640, 480, 4, 3), { nx: 1, ny: 1, tw: 640, th: 480 });
  const two = nxny(2, 640, 480, 4, 3);
  assert.ok(two.nx * two.ny >= 2);
  assert.deepEqual(two, { nx: 2, ny: 2, tw: 320, th: 240 });
  const wide = nxny(3, 1200, 300, 4, 3); // a wide strip: three side by side
  assert.deepEqual(wide, { nx: 3, ny: 1, tw: 400, th: 300 });
  for (const n of [1, 2, 3, 5, 7, 12]) {
    const t = nxny(n, 900, 500, 16, 9);
    assert.ok(t.nx * t.ny >= n, `${n} tiles fit`);
    assert.ok(t.nx * t.tw <= 900 && t.ny * t.th <= 500, `${n} tiles inside the container`);
    assert.ok(Math.abs(t.tw / t.th - 16 / 9) < 0.05, "the tiles keep the aspect");
  }
  assert.throws(() => nxny(0, 10, 10, 1, 1), /n must/);
});

test("tileAt finds the tile row-major and nothing past the last", () => {
  const t = { nx: 2, ny: 2, tw: 100, th: 75 };
  assert.equal(tileAt(t, 3, 10, 10), 0);
  assert.equal(tileAt(t, 3, 150, 10), 1);
  assert.equal(tileAt(t, 3, 10, 80), 2);
  assert.equal(tileAt(t, 3, 150, 80), null);
  assert.equal(tileAt(t, 3, 250, 10), null);
});

test("the cut list's camera at t: the last cut at or before t", () => {
  const cuts = [{ time: 0, camera: "a" }, { time: 2, camera: "b" }, { time: 5, camera: "a" }];
  assert.equal(cutCamera(cuts, 1.99), "a");
  assert.equal(cutCamera(cuts, 2), "b");
  assert.equal(cutCamera(cuts, 9), "a");
  assert.equal(cutCamera([{ time: 1, camera: "a" }], 0.5), null);
});

test("director messages are validated", () => {
  assert.deepEqual(parseDirectorToHost({ type: "cut", camera: "cam2" }), { type: "cut", camera: "cam2" });
  assert.deepEqual(parseDirectorToHost({ type: "size", width: 200.4, height: 150 }), { type: "size", width: 200, height: 150 });
  assert.throws(() => parseDirectorToHost({ type: "cut", camera: "" }), /camera/);
  assert.throws(() => parseDirectorToHost({ type: "size", width: 0, height: 10 }), /out of/);
});

test("the shared time tells the other views, never repeats, and names who moved it", () => {
  const t = new SharedTime();
  const heard: string[] = [];
  const sub = t.onChange((uri, time, source) => heard.push(`${uri}@${time}:${source}`));
  t.set("a", 1, "tracks");
  t.set("a", 1, "preview"); // the preview echoing the time it was given: no event
  t.set("b", 2, "director");
  assert.deepEqual(heard, ["a@1:tracks", "b@2:director"]);
  assert.equal(t.get("a"), 1);
  assert.equal(t.get("c"), 0);
  sub.dispose();
  t.set("a", 3, "tracks");
  assert.equal(heard.length, 2);
  assert.throws(() => t.set("a", NaN, "x"), /not a number/);
});

test("the CS tree: ambient first, the hierarchy, keys and what positions what", () => {
  const items = csItems(scene());
  assert.equal(items[0].label, "ambient light");
  assert.equal(items[0].description, "(0.1, 0.1, 0.1)");
  assert.deepEqual(items.slice(1).map((i) => i.label), ["cam", "floor", "k1"]);
  const floor = items[2];
  assert.equal(floor.children[0].label, "ball");
  assert.deepEqual(floor.children[0].children.map((c) => c.label), ["at 0", "at 2..4", "at 6", "positions cam (target)"]);
  assert.equal(floor.children[0].children[1].description, "C1 p (0, 0, 0) wheel");
  assert.deepEqual(items[3].children.map((c) => c.label), ["positions floor (p)"]);
  const noCam = { ...scene(), defaultCamera: true };
  assert.equal(csItems(noCam)[1].label, "default camera");
});

test("films: numbered frame folders, GIFs and .fddfilm stores, in frame order", () => {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), "fdd-films-"));
  try {
    const f = path.join(root, "films", "ball-1");
    fs.mkdirSync(f, { recursive: true });
    for (const n of ["0002.png", "0010.png", "0001.png", "contact.png", "preview.gif"]) fs.writeFileSync(path.join(f, n), "x");
    fs.writeFileSync(path.join(root, "a.fddfilm"), "x");
    fs.mkdirSync(path.join(root, "one"));
    fs.writeFileSync(path.join(root, "one", "0001.png"), "x"); // a single frame is not a film
    fs.mkdirSync(path.join(root, "node_modules", "x"), { recursive: true });
    fs.writeFileSync(path.join(root, "node_modules", "x", "y.gif"), "x");
    const films = findFilms(root);
    assert.deepEqual(films.map((x) => `${x.kind}:${x.label}:${x.frames}`),
      ["fddfilm:a.fddfilm:0", "frames:films/ball-1:3", "gif:films/ball-1/preview.gif:0"]);
    assert.deepEqual(frameFiles(f).map((p) => path.basename(p)), ["0001.png", "0002.png", "0010.png"]);
  } finally {
    fs.rmSync(root, { recursive: true, force: true });
  }
  assert.equal(fpsOfTimes([0, 0.04, 0.08, 0.12], 25), 25);
  assert.equal(fpsOfTimes([1], 12), 12);
  assert.throws(() => fpsOfTimes([1, 1], 12), /do not increase/);
});
