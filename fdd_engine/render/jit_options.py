"""The compile options of every render kernel (render/jit_*.py, shapes/*.py), and the cache check.

Importing this module first makes the cached machine code match all JIT sources (jit_cache): every
module with a kernel imports its options from here, so the check runs before any of them loads.
"""

from __future__ import annotations

import warnings

from numba.core.cpu_options import ParallelOptions
from numba.core.errors import NumbaPerformanceWarning

from fdd_engine.render.jit_cache import ensure_fresh

ensure_fresh()

__all__ = ["FASTMATH", "JIT_OPTS", "NO_PARALLEL_TRANSFORMS"]

#: LLVM fast-math flags of every kernel (docs/render.md, "Kernels", explains the choice).
FASTMATH = {"arcp", "contract"}
#: Numba's parallel pipeline with every parallel transform off: nothing becomes a parallel loop, so
#: code built with it never enters OpenMP, yet Numba generates it several times faster than with its
#: plain pipeline, for the same results (measured: the row function drew a 320x240 spp 16 frame on
#: one thread in 0.056 s against 0.41 s; docs/render.md, "Compilation pipeline").
NO_PARALLEL_TRANSFORMS = ParallelOptions({"comprehension": False, "prange": False, "setitem": False,
                                          "reduction": False, "numpy": False, "stencil": False,
                                          "fusion": False, "inplace_binop": False})
"""An options object, not a dict: Numba empties a dict of parallel options as it reads it, so one dict
shared by several functions would turn every transform on for all but the first (it did)."""
#: Compile options shared by every JIT function (cached to disk; numpy semantics for division).
JIT_OPTS = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH, "parallel": NO_PARALLEL_TRANSFORMS}
# what Numba says of each function built so, once per compilation
warnings.filterwarnings("ignore", category=NumbaPerformanceWarning,
                        message="\\nThe keyword argument 'parallel=True' was specified but no transformation")
