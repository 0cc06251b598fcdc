"""The packed layout of a primitive in the render kernels' arrays (render/jit_scene.py fills them).

One row of `prim_i` (int64) and one of `prim_f` (float64) per primitive; a shape module writes its
own parameters into PF_P0 / PF_P1 (and a tube its segment ranges), everything else is common.
"""

from __future__ import annotations

# prim_i columns
PI_KIND, PI_SEG0, PI_NSEG, PI_CHUNK0, PI_NCHUNK, PI_STATE_A, PI_STATE_B, PI_NEEDS_UV, PI_CONVEX = range(9)
PI_COLS = 9
# prim_f columns: 0..11 inverse world matrix rows 0-2 (row-major 3 x 4), then shape parameters
PF_P0, PF_P1, PF_W, PF_BX, PF_BY, PF_BZ, PF_BR = 12, 13, 14, 15, 16, 17, 18
# a world-space sphere enclosing the primitive (with a safety margin): rays that miss it skip the test
PF_CX, PF_CR2 = 19, 22
# the eye in the primitive's CS (every primary ray starts there), a plane's constant world normal
PF_EYE, PF_NRM = 23, 26
PF_COLS = 29
#: Relative and absolute margins on the culling spheres, far above the round-off of any hit test.
CULL_REL, CULL_ABS = 1e-6, 1e-9
