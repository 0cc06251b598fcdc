"""Small drawing helpers for hover images: an opaque canvas, bars, antialiased 2D lines (the
engine's rasteriser) and a 3×5 pixel font for numbers.

Images are drawn in display space (the colours below are what the PNG holds), on an opaque
neutral background so that they read the same on dark and light editor themes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fdd_engine.render.raster import composite, line_coverage

Colour = tuple[float, float, float]
Image = NDArray[np.float32]

BACKGROUND: Colour = (0.16, 0.17, 0.19)
TEXT: Colour = (0.86, 0.86, 0.86)
DIM: Colour = (0.42, 0.44, 0.48)
GRID: Colour = (0.26, 0.27, 0.31)
HIGHLIGHT: Colour = (1.0, 0.72, 0.15)
AT_BAR: Colour = (0.33, 0.58, 0.95)
SURFACE_BAR: Colour = (0.36, 0.78, 0.48)
PARAM_BAR: Colour = (0.72, 0.48, 0.92)  # a parameter track's states (violet)
CUT: Colour = (0.95, 0.33, 0.36)
AXES: tuple[Colour, Colour, Colour] = ((0.95, 0.35, 0.35), (0.4, 0.85, 0.4), (0.4, 0.6, 1.0))

_FONT: dict[str, tuple[str, ...]] = {
    "0": ("###", "#.#", "#.#", "#.#", "###"),
    "1": (".#.", "##.", ".#.", ".#.", "###"),
    "2": ("###", "..#", "###", "#..", "###"),
    "3": ("###", "..#", ".##", "..#", "###"),
    "4": ("#.#", "#.#", "###", "..#", "..#"),
    "5": ("###", "#..", "###", "..#", "###"),
    "6": ("###", "#..", "###", "#.#", "###"),
    "7": ("###", "..#", ".#.", ".#.", ".#."),
    "8": ("###", "#.#", "###", "#.#", "###"),
    "9": ("###", "#.#", "###", "..#", "###"),
    ".": ("...", "...", "...", "...", ".#."),
    "-": ("...", "...", "###", "...", "..."),
    "s": (".##", "#..", ".#.", "..#", "##."),
    "t": (".#.", "###", ".#.", ".#.", ".##"),
    "=": ("...", "###", "...", "###", "..."),
    " ": ("...", "...", "...", "...", "..."),
}
_GLYPHS = {c: np.array([[ch == "#" for ch in row] for row in rows]) for c, rows in _FONT.items()}


def canvas(width: int, height: int, colour: Colour = BACKGROUND) -> Image:
    img = np.empty((height, width, 3), dtype=np.float32)
    img[:] = np.asarray(colour, dtype=np.float32)
    return img


def fill(img: Image, x0: float, y0: float, x1: float, y1: float, colour: Colour) -> None:
    """Fill the pixel rectangle [x0, x1) × [y0, y1), rounded to whole pixels and clipped."""
    h, w = img.shape[:2]
    a, b = max(0, int(round(x0))), min(w, int(round(x1)))
    c, d = max(0, int(round(y0))), min(h, int(round(y1)))
    if a < b and c < d:
        img[c:d, a:b] = np.asarray(colour, dtype=np.float32)


def lines(img: Image, p0: NDArray[np.float64], p1: NDArray[np.float64], colour: Colour) -> None:
    """Antialiased segments p0 → p1 (N, 2) in continuous pixel coordinates."""
    p0 = np.asarray(p0, dtype=np.float64).reshape(-1, 2)
    if p0.shape[0] == 0:
        return
    h, w = img.shape[:2]
    composite(img, line_coverage(p0, np.asarray(p1, dtype=np.float64).reshape(-1, 2), w, h), colour)


def text_width(s: str, scale: int = 1) -> int:
    return len(s) * 4 * scale - scale if s else 0


def text(img: Image, s: str, x: float, y: float, colour: Colour = TEXT, scale: int = 1) -> None:
    """Write `s` with its top-left corner at (x, y); characters outside the font raise."""
    h, w = img.shape[:2]
    col = np.asarray(colour, dtype=np.float32)
    cx = int(round(x))
    top = int(round(y))
    for ch in s:
        g = _GLYPHS.get(ch)
        if g is None:
            raise ValueError(f"no glyph for {ch!r}")
        big = np.kron(g, np.ones((scale, scale), dtype=bool))
        ys, xs = np.nonzero(big)
        ys, xs = ys + top, xs + cx
        keep = (xs >= 0) & (xs < w) & (ys >= 0) & (ys < h)
        img[ys[keep], xs[keep]] = col
        cx += 4 * scale


def number(x: float) -> str:
    """A short label for a time or a coordinate: at most two decimals, no trailing zeros."""
    s = f"{x:.2f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s
