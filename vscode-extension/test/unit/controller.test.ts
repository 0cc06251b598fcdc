import assert from "node:assert/strict";
import { test } from "node:test";
import { PreviewController } from "../../src/preview/controller";
import type { FramesResult, SceneResult, ToWebview, ViewRequest } from "../../src/preview/protocol";

const R = (l0: number, c0: number, l1: number, c1: number) => ({ start: { line: l0, character: c0 }, end: { line: l1, character: c1 } });

function sceneV(version: number, errors = 0): SceneResult {
  return { version, duration: 4, fps: 25, size: [320, 240], errors, warnings: 0, cameras: ["cam"], cuts: [],
    objects: [
      { id: 0, name: "ball", kind: "sphere", parent: null, range: R(1, 0, 5, 1), nameRange: R(1, 7, 1, 11), autoNamed: false },
      { id: 1, name: "cam", kind: "camera", parent: null, range: R(6, 0, 6, 30), nameRange: R(6, 7, 6, 10), autoNamed: false },
    ] };
}
const framesV = (version: number): FramesResult => ({ version, width: 100, height: 80, objects: [],
  frames: [{ time: 0, camera: "cam", lines: [{ object: 0, points: [version, 0, 10, 10] }] }] });
const view: ViewRequest = { purpose: "run", start: 0, end: 4, count: 121, width: 100, height: 80,
  camera: { kind: "active" }, options: { grid: true, keys: true, axes: false, traces: false, bounds: false }, focus: "ball" };

function harness() {
  const posted: ToWebview[] = [];
  const requests: { method: string; params: any }[] = [];
  const revealed: unknown[] = [];
  const times: number[] = [];
  let timers: (() => void)[] = [];
  let version = 1, errors = 0, fail: string | null = null;
  const c = new PreviewController({
    uri: "file:///w/demo.fdd",
    request: async <T>(method: string, params: unknown): Promise<T> => {
      requests.push({ method, params });
      if (fail) throw new Error(fail);
      return (method === "fdd/scene" ? sceneV(version, errors) : framesV(version)) as T;
    },
    post: (m) => posted.push(m),
    reveal: (r) => revealed.push(r),
    onTime: (t) => times.push(t),
    setTimer: (fn) => { timers.push(fn); return fn; },
    clearTimer: (h) => { timers = timers.filter((f) => f !== h); },
    debounceMs: 200,
    log: () => {},
  });
  return {
    c, posted, requests, revealed, times,
    set: (v: number, e = 0, f: string | null = null) => { version = v; errors = e; fail = f; },
    fire: async () => { const ts = timers; timers = []; for (const t of ts) t(); await new Promise((r) => setImmediate(r)); },
    pendingTimers: () => timers.length,
  };
}

test("ready sends the scene and its status; a view asks fdd/frames with the documented params", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  assert.deepEqual(h.requests[0], { method: "fdd/scene", params: { textDocument: { uri: "file:///w/demo.fdd" } } });
  assert.equal(h.posted[0].type, "scene");
  assert.deepEqual(h.posted[1], { type: "status", errors: 0, warnings: 0, stale: false, message: null });
  await h.c.handle({ type: "view", seq: 1, view });
  const fr = h.requests[1];
  assert.equal(fr.method, "fdd/frames");
  assert.deepEqual(fr.params, { textDocument: { uri: "file:///w/demo.fdd" }, start: 0, end: 4, count: 121, width: 100,
    height: 80, camera: { kind: "active" }, options: { ...view.options, controls: true }, focus: "ball" });
  const f = h.posted.at(-1) as Extract<ToWebview, { type: "frames" }>;
  assert.equal(f.type, "frames");
  assert.equal(f.seq, 1);
  assert.equal(f.result.version, 1);
});

test("edits are debounced: a burst of changes asks once, after the delay", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  await h.c.handle({ type: "view", seq: 1, view });
  const n = h.requests.length;
  h.c.documentChanged(); h.c.documentChanged(); h.c.documentChanged();
  assert.equal(h.pendingTimers(), 1);
  assert.equal(h.requests.length, n, "nothing asked before the delay");
  h.set(2);
  await h.fire();
  await new Promise((r) => setImmediate(r));
  assert.deepEqual(h.requests.slice(n).map((r) => r.method), ["fdd/scene", "fdd/frames"]);
  const f = h.posted.at(-1) as Extract<ToWebview, { type: "frames" }>;
  assert.equal(f.result.version, 2);
});

test("an edit with errors keeps the last good frames on screen and says so", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  await h.c.handle({ type: "view", seq: 1, view });
  h.set(2, 3);
  h.c.documentChanged();
  await h.fire();
  await new Promise((r) => setImmediate(r));
  const frames = h.posted.filter((m) => m.type === "frames");
  assert.equal(frames.length, 1, "the broken version's frames are not shown");
  assert.deepEqual(h.posted.at(-1), { type: "status", errors: 3, warnings: 0, stale: true, message: null });
  // Fixed again: the new frames come through.
  h.set(3, 0);
  h.c.documentChanged();
  await h.fire();
  await new Promise((r) => setImmediate(r));
  assert.equal((h.posted.at(-1) as any).result.version, 3);
});

test("a failing server keeps the picture and reports the message", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  h.set(1, 0, "the FDD language server is not running");
  h.c.documentChanged();
  await h.fire();
  assert.deepEqual(h.posted.at(-1), { type: "status", errors: 0, warnings: 0, stale: true,
    message: "the FDD language server is not running" });
});

test("select reveals the object's name; the cursor highlights the innermost object", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  await h.c.handle({ type: "select", object: 1 });
  assert.deepEqual(h.revealed, [R(6, 7, 6, 10)]);
  h.c.cursorMoved({ line: 3, character: 4 });
  assert.deepEqual(h.posted.at(-1), { type: "highlight", object: 0 });
  h.c.cursorMoved({ line: 9, character: 0 });
  assert.deepEqual(h.posted.at(-1), { type: "highlight", object: null });
  await h.c.handle({ type: "time", time: 1.5, playing: true });
  assert.deepEqual(h.times, [1.5]);
});

test("malformed messages are dropped without a request", async () => {
  const h = harness();
  for (const bad of [null, 3, { type: "nope" }, { type: "view", seq: 1, view: { ...view, count: 0 } },
    { type: "view", seq: 1, view: { ...view, camera: { kind: "free", matrix: [[1]], distance: 1, magnification: 1 } } },
    { type: "select", object: "ball" }]) {
    await h.c.handle(bad);
  }
  assert.equal(h.requests.length, 0);
  assert.equal(h.posted.length, 0);
});

test("while a request runs, a newer one waits and replaces older waiting ones", async () => {
  const h = harness();
  await h.c.handle({ type: "ready" });
  const single = (seq: number): unknown => ({ type: "view", seq, view: { ...view, purpose: "single", count: 1 } });
  const p1 = h.c.handle(single(1));
  void h.c.handle(single(2));
  void h.c.handle(single(3));
  await p1;
  await new Promise((r) => setImmediate(r));
  const seqs = h.posted.filter((m) => m.type === "frames").map((m) => (m as any).seq);
  assert.deepEqual(seqs, [1, 3]);
});
