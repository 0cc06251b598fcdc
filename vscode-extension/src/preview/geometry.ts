// Screen-space helpers of the preview: picking an object by its drawn lines and the box of what is
// drawn (for "fit"). Pixel coordinates, origin top left, as fdd/frames returns them.
import type { Box } from "../camera";
import type { Frame } from "./protocol";

function segmentDistance(px: number, py: number, x0: number, y0: number, x1: number, y1: number): number {
  const dx = x1 - x0, dy = y1 - y0;
  const L = dx * dx + dy * dy;
  const t = L > 0 ? Math.min(1, Math.max(0, ((px - x0) * dx + (py - y0) * dy) / L)) : 0;
  return Math.hypot(px - (x0 + t * dx), py - (y0 + t * dy));
}

/** The object whose drawn line passes nearest to (x, y), within `tolerance` pixels; null if none.
 * Lines of object -1 (grid, traces, axes) are never picked. */
export function pick(frame: Frame, x: number, y: number, tolerance = 6): number | null {
  let best: number | null = null;
  let bestD = tolerance;
  for (const line of frame.lines) {
    if (line.object < 0) continue;
    const p = line.points;
    for (let i = 0; i + 3 < p.length; i += 2) {
      const d = segmentDistance(x, y, p[i], p[i + 1], p[i + 2], p[i + 3]);
      if (d <= bestD) { bestD = d; best = line.object; }
    }
    if (p.length === 2) {
      const d = Math.hypot(x - p[0], y - p[1]);
      if (d <= bestD) { bestD = d; best = line.object; }
    }
  }
  return best;
}

/** The pixel box of the objects' lines (the grid and other helpers left out); null when nothing is drawn. */
export function contentBox(frame: Frame): Box | null {
  let minX = Infinity, minY = Infinity, maxX = -Infinity, maxY = -Infinity;
  for (const line of frame.lines) {
    if (line.object < 0) continue;
    const p = line.points;
    for (let i = 0; i + 1 < p.length; i += 2) {
      if (!Number.isFinite(p[i]) || !Number.isFinite(p[i + 1])) continue;
      minX = Math.min(minX, p[i]); maxX = Math.max(maxX, p[i]);
      minY = Math.min(minY, p[i + 1]); maxY = Math.max(maxY, p[i + 1]);
    }
  }
  return minX <= maxX ? { minX, minY, maxX, maxY } : null;
}
