"""Running Mitsuba from the engine: lazy import, variant choice, rendering, log capture.

Mitsuba's JIT variants can abort the whole process (LLVM 15/16 on Debian: "LLVM ERROR: Cannot
select ... fminimum"), so a JIT variant is only trusted after a throw-away subprocess has rendered
a tiny scene with it. The answer is cached in memory and on disk, keyed by everything that changes
it (interpreter, Mitsuba and Dr.Jit versions, the libLLVM files present, DRJIT_LIBLLVM_PATH).
"""

from __future__ import annotations

import contextlib
import glob
import hashlib
import json
import os
import subprocess
import sys
from collections.abc import Iterator
from importlib import metadata
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fdd_engine.atomic import write_text

DEFAULT_PREFER: tuple[str, ...] = ("llvm_ad_rgb", "scalar_rgb")
FALLBACK_VARIANT = "scalar_rgb"
PROBE_TIMEOUT_S = 180.0
ENV_VARIANT = "FDD_MITSUBA_VARIANT"
"""Set to a variant name to skip probing (the variant must exist in the installed Mitsuba)."""

_memo: dict[str, str] = {}
_LLVM_GLOBS = ("/usr/lib/libLLVM*.so*", "/usr/lib/*-linux-gnu/libLLVM*.so*",
               "/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/local/lib/libLLVM*.so*", "/usr/lib64/libLLVM*.so*")

_PROBE = """
import sys
import mitsuba as mi
mi.set_variant(sys.argv[1])
scene = mi.load_dict({
    "type": "scene", "integrator": {"type": "direct"},
    "sensor": {"type": "perspective", "fov": 40.0,
               "to_world": mi.ScalarTransform4f().look_at(origin=[0, 0, 4], target=[0, 0, 0], up=[0, 1, 0]),
               "film": {"type": "hdrfilm", "width": 4, "height": 4},
               "sampler": {"type": "independent", "sample_count": 2}},
    "ball": {"type": "sphere"}, "light": {"type": "point", "position": [0, 0, 3]}})
img = mi.render(scene)
print("fdd-variant-ok", float(sum(mi.TensorXf(img).numpy().ravel())) >= 0.0)
"""


def import_mitsuba() -> ModuleType:
    """`mitsuba`, with a variant set (scalar_rgb if none is yet): building types needs one."""
    import mitsuba as mi

    if mi.variant() is None:
        mi.set_variant(FALLBACK_VARIANT)
    return mi


def _fingerprint() -> str:
    parts: list[str] = [sys.executable, os.environ.get("DRJIT_LIBLLVM_PATH", "")]
    for dist in ("mitsuba", "drjit"):
        try:
            parts.append(f"{dist}={metadata.version(dist)}")
        except metadata.PackageNotFoundError:
            parts.append(f"{dist}=?")
    for pattern in _LLVM_GLOBS:  # shallow patterns only: a recursive walk of /usr/lib is far too slow
        parts += sorted(glob.glob(pattern))
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


def _cache_file() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "fdd" / "mitsuba-variants.json"


def _read_cache() -> dict[str, bool]:
    try:
        data = json.loads(_cache_file().read_text())
        return {k: bool(v) for k, v in data.get(_fingerprint(), {}).items()}
    except (OSError, ValueError, AttributeError):
        return {}


def _write_cache(variant: str, ok: bool) -> None:
    path = _cache_file()
    try:
        data = json.loads(path.read_text()) if path.exists() else {}
        if not isinstance(data, dict):
            data = {}
    except (OSError, ValueError):
        data = {}
    data.setdefault(_fingerprint(), {})[variant] = ok
    with contextlib.suppress(OSError):
        path.parent.mkdir(parents=True, exist_ok=True)
        write_text(path, json.dumps(data))


def probe_variant(variant: str, timeout_s: float = PROBE_TIMEOUT_S) -> bool:
    """True if `variant` renders a tiny scene in a child process (a crash there cannot hurt us)."""
    try:
        res = subprocess.run([sys.executable, "-c", _PROBE, variant], capture_output=True, text=True,
                             timeout=timeout_s, stdin=subprocess.DEVNULL)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return res.returncode == 0 and "fdd-variant-ok True" in res.stdout


def _works(variant: str, available: list[str]) -> bool:
    if variant not in available:
        return False
    if not variant.startswith(("llvm_", "cuda_")):
        return True  # scalar variants compile ahead of time: nothing to abort
    cached = _read_cache()
    if variant in cached:
        return cached[variant]
    ok = probe_variant(variant)
    _write_cache(variant, ok)
    return ok


def choose_variant(prefer: tuple[str, ...] = DEFAULT_PREFER) -> str:
    """The first variant of `prefer` that works here, else scalar_rgb; never crashes the process."""
    forced = os.environ.get(ENV_VARIANT)
    key = forced or "|".join(prefer)
    if key in _memo:
        return _memo[key]
    import mitsuba as mi

    available = list(mi.variants())
    if forced:
        if forced not in available:
            raise RuntimeError(f"{ENV_VARIANT}={forced!r} is not a Mitsuba variant here "
                               f"(available: {', '.join(available)})")
        _memo[key] = forced
        return forced
    for v in (*prefer, FALLBACK_VARIANT):
        if _works(v, available):
            _memo[key] = v
            return v
    raise RuntimeError(f"no usable Mitsuba variant among {prefer + (FALLBACK_VARIANT,)}")


def render_dict(scene_dict: dict[str, Any], variant: str, *, seed: int = 0) -> NDArray[np.float32]:
    """Load and render a `frame_to_dict` scene under `variant`: (H, W, 3) linear radiance."""
    import mitsuba as mi

    if mi.variant() != variant:
        mi.set_variant(variant)
    scene = mi.load_dict(scene_dict)
    img = mi.render(scene, seed=seed)
    return np.array(img, dtype=np.float32)[..., :3]


def render_file(path: str, variant: str, *, seed: int = 0) -> NDArray[np.float32]:
    """As `render_dict`, for a scene written by `write_xml`."""
    import mitsuba as mi

    if mi.variant() != variant:
        mi.set_variant(variant)
    scene = mi.load_file(os.fspath(path))
    img = mi.render(scene, seed=seed)
    return np.array(img, dtype=np.float32)[..., :3]


@contextlib.contextmanager
def capture_log(level: str = "Warn") -> Iterator[list[tuple[str, str]]]:
    """Collect Mitsuba's log lines at `level` and above as (level, text) while the block runs.

    Replaces the logger's appenders for the duration (Mitsuba prints to stderr otherwise) and
    restores them afterwards; errors still raise as exceptions as usual."""
    mi = import_mitsuba()
    lines: list[tuple[str, str]] = []

    class _Collect(mi.Appender):  # type: ignore[misc,name-defined]
        def append(self, lvl: Any, text: str) -> None:
            lines.append((str(lvl).rsplit(".", 1)[-1], text))

        def log_progress(self, *args: Any) -> None:
            pass

    logger = mi.logger()
    old = [logger.appender(i) for i in range(logger.appender_count())]
    old_level = logger.log_level()
    collector = _Collect()
    logger.clear_appenders()
    logger.add_appender(collector)
    logger.set_log_level(getattr(mi.LogLevel, level))
    try:
        yield lines
    finally:
        logger.clear_appenders()
        for a in old:
            logger.add_appender(a)
        logger.set_log_level(old_level)
