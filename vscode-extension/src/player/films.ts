// The player's films: what in a folder tree is a rendered film (a folder of numbered PNG frames, a
// GIF, a .fddfilm store), and a .fddfilm's frame rate from `fddc film info --json`'s times. Node's fs
// only (no VS Code), unit-tested on real folders.
import * as fs from "fs";
import * as path from "path";

export interface Film { kind: "frames" | "gif" | "fddfilm"; path: string; label: string; frames: number }

const FRAME_RE = /^(?:frame_)?\d+\.png$/;
const SKIP = new Set(["node_modules", ".git", ".venv", "out", "out-test"]);

/** The numbered PNG frames of a folder, in frame order (frame_0001.png or 0001.png). */
export function frameFiles(dir: string): string[] {
  return fs.readdirSync(dir).filter((f) => FRAME_RE.test(f))
    .sort((a, b) => Number(a.replace(/\D/g, "")) - Number(b.replace(/\D/g, ""))).map((f) => path.join(dir, f));
}

/** Every film under `root` (at most `depth` folders down), labelled relative to `root`. A folder with
 * at least two numbered PNGs is a film of frames. */
export function findFilms(root: string, depth = 6): Film[] {
  const out: Film[] = [];
  const walk = (dir: string, left: number) => {
    let entries: fs.Dirent[];
    try { entries = fs.readdirSync(dir, { withFileTypes: true }); } catch { return; }
    const frames = entries.filter((e) => e.isFile() && FRAME_RE.test(e.name)).length;
    if (frames >= 2) out.push({ kind: "frames", path: dir, label: path.relative(root, dir) || ".", frames });
    for (const e of entries) {
      const p = path.join(dir, e.name);
      if (e.isDirectory()) { if (left > 0 && !SKIP.has(e.name)) walk(p, left - 1); }
      else if (e.isFile() && e.name.toLowerCase().endsWith(".gif")) out.push({ kind: "gif", path: p, label: path.relative(root, p), frames: 0 });
      else if (e.isFile() && e.name.endsWith(".fddfilm")) out.push({ kind: "fddfilm", path: p, label: path.relative(root, p), frames: 0 });
    }
  };
  walk(root, depth);
  return out.sort((a, b) => a.label.localeCompare(b.label));
}

/** A film's frames per second from its frame times (evenly spaced, as `fddc film info --json` gives
 * them); `fallback` for a single frame. Uneven times use the mean spacing. */
export function fpsOfTimes(times: number[], fallback: number): number {
  if (times.length < 2) return fallback;
  const span = times[times.length - 1] - times[0];
  if (!(span > 0)) throw new Error(`the film's frame times do not increase (${times[0]} .. ${times[times.length - 1]})`);
  return (times.length - 1) / span;
}
