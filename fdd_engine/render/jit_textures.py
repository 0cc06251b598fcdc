"""The seven procedural textures of the thesis (B.3.6, Table D.2) and bilinear picture lookup, one
point at a time, compiled with numba: the only implementation, called by the render kernel and (through
textures.evaluate_texture / sample_bilinear) by the Mitsuba export's texture baking.

The thesis names the textures but its Table D.2 (pictures of them) is lost, so each pattern is
designed here and defined exactly in docs/render.md. 2D textures read the primitive's normalised
parametrisation (u, v); 3D textures read the hit point in the object's CS, in metres. A surface's
`scale` repeats a 2D pattern `scale` times over [0, 1] and shrinks a 3D pattern by `scale`. A
texture's id is its index in TEXTURE_NAMES.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from fdd_engine.render.jit_options import JIT_OPTS

Array = NDArray[np.float64]
IntArray = NDArray[np.int64]

_OPTS = JIT_OPTS

#: The procedural textures by kernel id, and the coordinates each reads (2: (u, v); 3: object point).
TEXTURE_NAMES = ("chessboard", "chessboard3d", "mandelbrot", "rainbow", "rubik", "waves", "yinyang")
TEXTURE_DIMS = {"chessboard": 2, "chessboard3d": 3, "mandelbrot": 2, "rainbow": 2, "rubik": 2, "waves": 3,
                "yinyang": 2}

LIGHT_V = 0.9
DARK_V = 0.05
_DOT2 = 0.15**2
_BORDER = 0.06
_TWO_PI = 2.0 * np.pi
_RUBIK = np.array([
    [0.95, 0.95, 0.95], [0.95, 0.80, 0.00], [0.75, 0.02, 0.02],
    [0.95, 0.35, 0.00], [0.00, 0.20, 0.75], [0.00, 0.55, 0.15],
])
_DEEP = (0.02, 0.10, 0.30)
_CREST = (0.45, 0.75, 0.95)
_MANDEL_ITERS = 48


@njit(**_OPTS)
def pymod(a: float, b: float) -> float:
    """numpy's float modulo (sign of the divisor), which C fmod is not."""
    m = np.fmod(a, b)
    if m != 0.0:
        if (b < 0.0) != (m < 0.0):
            m += b
    else:
        m = math.copysign(0.0, b)
    return m


@njit(**_OPTS)
def frac(x: float) -> float:
    return x - math.floor(x)


@njit(**_OPTS)
def _two(light: bool) -> tuple[float, float, float]:
    v = LIGHT_V if light else DARK_V
    return v, v, v


@njit(**_OPTS)
def chessboard(u: float, v: float, scale: float) -> tuple[float, float, float]:
    k = 8.0 * scale
    cx = np.int64(math.floor(u * k))
    cy = np.int64(math.floor(v * k))
    return _two((cx + cy) % 2 == 0)


@njit(**_OPTS)
def chessboard3d(x: float, y: float, z: float, scale: float) -> tuple[float, float, float]:
    k = 4.0 * scale
    c = (np.int64(math.floor(x * k + 0.5)) + np.int64(math.floor(y * k + 0.5))
         + np.int64(math.floor(z * k + 0.5)))
    return _two(c % 2 == 0)


@njit(**_OPTS)
def mandelbrot(u: float, v: float, scale: float) -> tuple[float, float, float]:
    cr = -2.25 + 3.0 * frac(u * scale)
    ci = -1.5 + 3.0 * frac(v * scale)
    zr = 0.0
    zi = 0.0
    count = -1.0
    for i in range(_MANDEL_ITERS):
        # numpy keeps iterating a point whose first escape gave a negative smoothed count
        if count >= 0.0:
            break
        nr = zr * zr - zi * zi + cr
        ni = zr * zi + zi * zr + ci
        zr, zi = nr, ni
        mag = math.hypot(zr, zi)
        if mag > 4.0:
            count = i + 1 - math.log2(math.log2(mag))
    if count < 0.0:
        return 0.0, 0.0, 0.0
    s = count / _MANDEL_ITERS
    return (0.5 + 0.5 * math.cos(2 * np.pi * (3.0 * s + 0.0)),
            0.5 + 0.5 * math.cos(2 * np.pi * (3.0 * s + 0.33)),
            0.5 + 0.5 * math.cos(2 * np.pi * (3.0 * s + 0.67)))


@njit(**_OPTS)
def _hue(c: float, h: float) -> float:
    k = pymod(c + 6.0 * h, 6.0)
    return 1.0 - min(max(min(k, 4.0 - k), 0.0), 1.0)


@njit(**_OPTS)
def rainbow(u: float, scale: float) -> tuple[float, float, float]:
    h = frac(u * scale)
    return _hue(5.0, h), _hue(3.0, h), _hue(1.0, h)


@njit(**_OPTS)
def rubik(u: float, v: float, scale: float) -> tuple[float, float, float]:
    k = 3.0 * scale
    gx = u * k
    gy = v * k
    cx = np.int64(math.floor(gx))
    cy = np.int64(math.floor(gy))
    fx = gx - cx
    fy = gy - cy
    if fx < _BORDER or fx > 1 - _BORDER or fy < _BORDER or fy > 1 - _BORDER:
        return 0.02, 0.02, 0.02
    idx = ((cx * np.int64(73856093)) ^ (cy * np.int64(19349663))) % 6
    return _RUBIK[idx, 0], _RUBIK[idx, 1], _RUBIK[idx, 2]


@njit(**_OPTS)
def yinyang(u: float, v: float, scale: float) -> tuple[float, float, float]:
    x = 2.0 * frac(u * scale) - 1.0
    y = 2.0 * frac(v * scale) - 1.0
    if x * x + y * y > 1.0:
        return 0.5, 0.5, 0.5
    up2 = x * x + (y - 0.5) ** 2
    dn2 = x * x + (y + 0.5) ** 2
    if up2 < _DOT2:
        light = False
    elif dn2 < _DOT2:
        light = True
    elif up2 < 0.25:
        light = True
    elif dn2 < 0.25:
        light = False
    else:
        light = x > 0
    return _two(light)


@njit(**_OPTS)
def waves(x: float, y: float, z: float, scale: float) -> tuple[float, float, float]:
    k = 2 * np.pi * 4.0 * scale
    s = 0.5 + 0.25 * math.sin(k * (x + z)) + 0.25 * math.sin(k * (y - 0.5 * z))
    return (_DEEP[0] * (1 - s) + _CREST[0] * s, _DEEP[1] * (1 - s) + _CREST[1] * s,
            _DEEP[2] * (1 - s) + _CREST[2] * s)


@njit(**_OPTS)
def procedural(tex: int, u: float, v: float, x: float, y: float, z: float,
               scale: float) -> tuple[float, float, float]:
    """Colour of procedural texture `tex` at (u, v) / object point (x, y, z)."""
    if tex == 0:
        return chessboard(u, v, scale)
    if tex == 1:
        return chessboard3d(x, y, z, scale)
    if tex == 2:
        return mandelbrot(u, v, scale)
    if tex == 3:
        return rainbow(u, scale)
    if tex == 4:
        return rubik(u, v, scale)
    if tex == 5:
        return waves(x, y, z, scale)
    if tex == 6:
        return yinyang(u, v, scale)
    raise ValueError("unknown procedural texture id")


@njit(**_OPTS)
def procedural_many(tex: int, uv: Array, local: Array, scale: float, out: Array) -> None:
    """procedural at every row of uv (N, 2) / local (N, 3), into out (N, 3)."""
    for i in range(uv.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = procedural(tex, uv[i, 0], uv[i, 1], local[i, 0], local[i, 1],
                                                     local[i, 2], scale)


@njit(**_OPTS)
def picture_many(pixels: Array, meta: IntArray, uv: Array, scale: float, out: Array) -> None:
    """picture 0 of (pixels, meta) at every row of uv (N, 2), into out (N, 3)."""
    for i in range(uv.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = picture(pixels, meta, 0, uv[i, 0], uv[i, 1], scale)


@njit(inline="always", **_OPTS)
def picture(pixels: Array, meta: IntArray, q: int, u: float, v: float,
            scale: float) -> tuple[float, float, float]:
    """Bilinear, repeating lookup in picture q (texel centres at (i + 1/2)/W, v up)."""
    off, h, w = meta[q, 0], meta[q, 1], meta[q, 2]
    x = frac(u * scale) * w - 0.5
    y = (1.0 - frac(v * scale)) * h - 0.5
    x0 = np.int64(math.floor(x))
    y0 = np.int64(math.floor(y))
    fx = x - x0
    fy = y - y0
    xa, xb = x0 % w, (x0 + 1) % w
    ya, yb = y0 % h, (y0 + 1) % h
    ia, ib = off + ya * w + xa, off + ya * w + xb
    ic, id_ = off + yb * w + xa, off + yb * w + xb
    return (_bilerp(pixels, ia, ib, ic, id_, 0, fx, fy), _bilerp(pixels, ia, ib, ic, id_, 1, fx, fy),
            _bilerp(pixels, ia, ib, ic, id_, 2, fx, fy))


@njit(inline="always", **_OPTS)
def _bilerp(pixels: Array, ia: int, ib: int, ic: int, id_: int, c: int, fx: float, fy: float) -> float:
    top = pixels[ia, c] * (1 - fx) + pixels[ib, c] * fx
    bot = pixels[ic, c] * (1 - fx) + pixels[id_, c] * fx
    return top * (1 - fy) + bot * fy
