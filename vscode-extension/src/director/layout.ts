// The director's tiling: the thesis's NXNY rule (B.3.5) for n tiles of a fixed aspect ratio in a w × h
// container, and which tile a point is in. Plain TypeScript, unit-tested.

export interface Tiling { nx: number; ny: number; tw: number; th: number }

/** NXNY: grow the grid one column or one row at a time, whichever keeps the bigger tile, until it holds
 * n tiles; a tile keeps the aspect ratio aw : ah (the scene's image size). Integer pixels, as in the
 * thesis. */
export function nxny(n: number, w: number, h: number, aw: number, ah: number): Tiling {
  if (!Number.isInteger(n) || n < 1) throw new Error(`nxny: n must be a whole number >= 1, got ${n}`);
  if (!(w >= 1 && h >= 1 && aw > 0 && ah > 0)) throw new Error(`nxny: sizes must be positive (${w}x${h}, aspect ${aw}:${ah})`);
  w = Math.floor(w); h = Math.floor(h);
  let nx = 0, ny = 0, tw = 0, th = 0;
  while (nx * ny < n) {
    // A column more gives tiles w/(nx+1) wide; a row more gives tiles (h/(ny+1))·aw/ah wide.
    if (Math.floor(w / (nx + 1)) > Math.floor(Math.floor(h / (ny + 1)) / ah * aw)) {
      nx += 1;
      tw = Math.floor(w / nx);
      th = Math.max(1, Math.floor(tw / aw * ah));
      ny = Math.floor(h / th);
    } else {
      ny += 1;
      th = Math.floor(h / ny);
      tw = Math.max(1, Math.floor(th / ah * aw));
      nx = Math.floor(w / tw);
    }
  }
  return { nx, ny, tw, th };
}

/** The index of the tile at (x, y) (row-major from the top left), or null outside the n tiles. */
export function tileAt(t: Tiling, n: number, x: number, y: number): number | null {
  if (x < 0 || y < 0) return null;
  const col = Math.floor(x / t.tw), row = Math.floor(y / t.th);
  if (col >= t.nx || row >= t.ny) return null;
  const i = row * t.nx + col;
  return i < n ? i : null;
}

/** The camera the cut list makes active at t (the last cut at or before t), or null before the first. */
export function cutCamera(cuts: { time: number; camera: string }[], t: number): string | null {
  let best: { time: number; camera: string } | null = null;
  for (const c of cuts) if (c.time <= t + 1e-9 && (best === null || c.time >= best.time)) best = c;
  return best ? best.camera : null;
}
