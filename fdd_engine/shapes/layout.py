"""The packed layout of a primitive in the render kernel's arrays (render/packed.py fills them).

One row of `prim_i` (int64) and one of `prim_f` (float64) per primitive; a shape module writes its
own parameters into PF_P0 / PF_P1 (and a tube its segment ranges), everything else is common. The
columns are defined once, in the C kernel (render/kernel.h), and read from it here.
"""

from __future__ import annotations

from fdd_engine.render.kernel import ext

_L: dict[str, int] = ext.LAYOUT
# prim_i columns
PI_KIND: int = _L["PI_KIND"]
PI_SEG0: int = _L["PI_SEG0"]
PI_NSEG: int = _L["PI_NSEG"]
PI_CHUNK0: int = _L["PI_CHUNK0"]
PI_NCHUNK: int = _L["PI_NCHUNK"]
PI_STATE_A: int = _L["PI_STATE_A"]
PI_STATE_B: int = _L["PI_STATE_B"]
PI_NEEDS_UV: int = _L["PI_NEEDS_UV"]
PI_CONVEX: int = _L["PI_CONVEX"]
PI_COLS: int = _L["PI_COLS"]
# prim_f columns: 0..11 inverse world matrix rows 0-2 (row-major 3 x 4), the shape's parameters, the blend
# weight, a tube's bounding sphere, a world-space sphere enclosing the primitive (with a safety margin:
# rays that miss it skip the test), the eye in the primitive's CS, a plane's constant world normal
PF_P0: int = _L["PF_P0"]
PF_P1: int = _L["PF_P1"]
PF_W: int = _L["PF_W"]
PF_BX: int = _L["PF_BX"]
PF_BY: int = _L["PF_BY"]
PF_BZ: int = _L["PF_BZ"]
PF_BR: int = _L["PF_BR"]
PF_CX: int = _L["PF_CX"]
PF_CR2: int = _L["PF_CR2"]
PF_EYE: int = _L["PF_EYE"]
PF_NRM: int = _L["PF_NRM"]
PF_COLS: int = _L["PF_COLS"]
# surface state kinds and float columns
ST_COLOUR: int = _L["ST_COLOUR"]
ST_TEXTURE: int = _L["ST_TEXTURE"]
ST_PICTURE: int = _L["ST_PICTURE"]
SF_KD: int = _L["SF_KD"]
SF_KS: int = _L["SF_KS"]
SF_KE: int = _L["SF_KE"]
SF_N: int = _L["SF_N"]
SF_SCALE: int = _L["SF_SCALE"]
SF_COLS: int = _L["SF_COLS"]
# segments per bounding sphere in a tube's first culling level
TUBE_CHUNK: int = _L["TUBE_CHUNK"]
#: The kind code of each drawable kind's C math (render/kernel.c dispatches on it): KERNEL_ID.
KIND_CODES: dict[str, int] = dict(ext.KIND_CODES)
#: Relative and absolute margins on the culling spheres, far above the round-off of any hit test.
CULL_REL, CULL_ABS = 1e-6, 1e-9
