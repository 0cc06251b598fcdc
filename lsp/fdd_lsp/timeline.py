"""The timeline strip of an object hover: the whole scene duration, the object's AT and surface
states as bars, a row per parameter track (`radius { … }`, `up { … }`), the cut list as markers,
the hovered state highlighted.

Layout (pixels, for the default 480 × 72): an AT row, a surface row, then PARAM_ROW pixels per
parameter track (the strip grows by that much: `height_for`), a cut row, then the time axis with
its end labels. `Layout` gives the x of a time and each row's band, so that tests and the hover
text can say where things are.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fdd_lang import ir
from fdd_lsp import canvas as cv

WIDTH, HEIGHT = 480, 72
_MARGIN = 8
_MIN_BAR = 3.0  # a zero-length state is drawn this wide (centred on its time)
PARAM_ROW = 12  # pixels a parameter track's row adds to the strip


def height_for(height: int, params: int) -> int:
    """The strip's height for an object with `params` parameter tracks (`height`: without any)."""
    return height + PARAM_ROW * params


@dataclass(frozen=True)
class Layout:
    width: int
    height: int
    duration: float
    params: int = 0  # parameter-track rows (included in `height`)

    @property
    def left(self) -> float:
        return float(_MARGIN)

    @property
    def right(self) -> float:
        return float(self.width - _MARGIN)

    def x(self, t: float) -> float:
        d = self.duration if self.duration > 0 else 1.0
        return self.left + (self.right - self.left) * min(max(t / d, 0.0), 1.0)

    def row(self, name: str) -> tuple[float, float]:
        """(top, bottom) of the 'at', 'surface', 'param:K' (K-th parameter track) or 'cut' row."""
        extra = PARAM_ROW * self.params
        h = self.height - extra
        bands = {"at": (0.08, 0.36), "surface": (0.42, 0.58), "cut": (0.63, 0.75)}
        if name.startswith("param:"):
            k = int(name[6:])
            if not 0 <= k < self.params:
                raise ValueError(f"unknown timeline row {name!r}")
            top = round(0.58 * h) + 3 + PARAM_ROW * k
            return top, top + PARAM_ROW - 4
        if name not in bands:
            raise ValueError(f"unknown timeline row {name!r}")
        a, b = bands[name]
        shift = extra if name == "cut" else 0
        return round(a * h) + shift, round(b * h) + shift

    def bar(self, ta: float, tb: float) -> tuple[float, float]:
        x0, x1 = self.x(ta), self.x(tb)
        if x1 - x0 < _MIN_BAR:
            mid = (x0 + x1) / 2
            x0, x1 = mid - _MIN_BAR / 2, mid + _MIN_BAR / 2
        return x0, x1


def strip(obj: ir.Object, cuts: tuple[ir.Cut, ...], duration: float, highlight: tuple[str, int] | None = None,
          width: int = WIDTH, height: int = HEIGHT) -> np.ndarray:
    """The strip as a display-space image (height_for(height, tracks), width, 3); `height` is the
    strip's height without parameter tracks; `highlight` is ('at' | 'surface' | 'param:K', index)."""
    n = len(obj.param_tracks)
    height = height_for(height, n)
    lay = Layout(width, height, duration, n)
    img = cv.canvas(width, height)
    rows: list[tuple[str, tuple, tuple]] = [("at", obj.track, cv.AT_BAR),
                                            ("surface", obj.surface, cv.SURFACE_BAR)]
    rows += [(f"param:{k}", tr.states, cv.PARAM_BAR) for k, tr in enumerate(obj.param_tracks)]
    for row, states, colour in rows:
        top, bottom = lay.row(row)
        mid = (top + bottom) / 2
        cv.fill(img, lay.left, mid, lay.right, mid + 1, cv.GRID)  # the row's rail
        ordered = sorted(range(len(states)), key=lambda i: (states[i].ta, states[i].tb))
        for a, b in zip(ordered, ordered[1:], strict=False):  # interpolations between states
            x0, x1 = lay.x(states[a].tb), lay.x(states[b].ta)
            cv.fill(img, x0, mid - 1, x1, mid + 2, cv.DIM)
        for i in ordered:
            st = states[i]
            x0, x1 = lay.bar(st.ta, st.tb)
            hot = highlight == (row, i)
            if hot:
                cv.fill(img, x0 - 1, top - 1, x1 + 1, bottom + 1, cv.TEXT)
            cv.fill(img, x0, top, x1, bottom, cv.HIGHLIGHT if hot else colour)
    top, bottom = lay.row("cut")
    for c in cuts:
        x = lay.x(c.time)
        cv.fill(img, x - 1, top, x + 1, bottom, cv.CUT)
        cv.lines(img, np.array([[x, top], [x, top]]), np.array([[x - 3, top - 3], [x + 3, top - 3]]), cv.CUT)
    axis = bottom + 3
    cv.fill(img, lay.left, axis, lay.right, axis + 1, cv.DIM)
    for k in range(11):
        x = lay.left + (lay.right - lay.left) * k / 10
        cv.fill(img, x, axis, x + 1, axis + (4 if k in (0, 5, 10) else 2), cv.DIM)
    label_y = axis + 5
    cv.text(img, "0", lay.left, label_y)
    end = cv.number(duration) + "s"
    cv.text(img, end, lay.right - cv.text_width(end) + 1, label_y)
    half = cv.number(duration / 2)
    cv.text(img, half, (lay.left + lay.right) / 2 - cv.text_width(half) / 2, label_y)
    return img
