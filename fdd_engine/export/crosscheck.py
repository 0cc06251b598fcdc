"""Cross-check: one frame rendered in-engine in a *matched* mode and by Mitsuba 3, then compared.

The in-engine Phong model and Mitsuba agree only on a common subset (docs/crosscheck.md). Matched
mode restricts the frame to it without touching either renderer, by rewriting the FrameState:

- ambient set to black and every surface state's specular colour to zero (diffuse only);
- point lights: Mitsuba's `point` emitter of intensity I gives a diffuse surface the radiance
  (kd/π)·I·cosθ/d², the engine with inverse-square falloff kd·Li·cosθ/d²; so the engine's frame
  gets Li = I/π (the light's intensity divided by π) and Mitsuba's frame keeps I;
- emission ke is a radiance in both (the engine adds ke, Mitsuba's `area` emitter has radiance
  ke), but Mitsuba's emitters also light their neighbours and the engine's do not: Mitsuba then
  renders two passes, the lit scene without area emitters plus the emitters alone over black
  BSDFs, so only the directly seen emission is compared;
- both use the box pixel filter (the mean of the samples landing in a pixel) and stratified
  jittered samples (the exporter's `independent` sampler is swapped for Mitsuba's `stratified`).

Both linear images are scaled by one exposure (the matched frames are dim: inverse-square falloff
on scenes lit for no falloff), turned into sRGB display values in [0, 1], and compared there:
PSNR, mean absolute error and FLIP (LDR).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fdd_engine.export.mitsuba import MitsubaExport, build_scene
from fdd_engine.export.mitsuba_nodes import Node, rgb, to_load_dict
from fdd_engine.frame import FrameState, ObjectState, SurfaceBlend
from fdd_lang import ir

Array = NDArray[np.float64]

__all__ = ["DEFAULT_SIZE", "DEFAULT_SPP", "DEFAULT_THRESHOLD_DB", "Comparison", "CrosscheckOptions",
           "CrosscheckResult", "Exporter", "MatchedFrames", "compare", "crosscheck", "display_values",
           "exposure_for", "flip", "heatmap", "matched_frames", "mitsuba_image", "psnr",
           "render_matched_engine", "square_spp", "write_outputs"]

DEFAULT_THRESHOLD_DB = 40.0
DEFAULT_SIZE = (160, 120)
DEFAULT_SPP = 64
EXPOSURE_PERCENTILE = 99.5
"""The exposure maps this percentile of the brighter image's max-channel values to EXPOSURE_TARGET."""
EXPOSURE_TARGET = 0.8
PSNR_CAP_DB = 100.0
"""PSNR reported for identical images (a finite number keeps the JSON valid)."""

Exporter = Callable[..., MitsubaExport]
"""build_scene's signature: (frame, size=, spp=, integrator=, rfilter=, base_dir=) -> MitsubaExport."""


# --------------------------------------------------------------------------- matched frames


@dataclass(frozen=True)
class MatchedFrames:
    engine: FrameState
    """For render_phong with inverse-square falloff: lights at intensity / π."""
    mitsuba: FrameState
    """For the exporter: lights as declared."""
    notes: tuple[str, ...] = ()


def _diffuse_only(state: ir.SurfaceState) -> ir.SurfaceState:
    if all(c == 0.0 for c in state.specular):
        return state
    return dataclasses.replace(state, specular=(0.0, 0.0, 0.0))


def _matched_surface(blend: SurfaceBlend) -> SurfaceBlend:
    b = _diffuse_only(blend.b) if blend.b is not None else None
    return SurfaceBlend(_diffuse_only(blend.a), b, blend.w)


def _scaled_light(s: ObjectState, factor: float) -> ObjectState:
    g = s.obj.geometry
    assert isinstance(g, ir.Light)
    obj = dataclasses.replace(s.obj, geometry=dataclasses.replace(g, intensity=float(g.intensity) * factor))
    return dataclasses.replace(s, obj=obj)


def matched_frames(frame: FrameState) -> MatchedFrames:
    """The frame restricted to what both renderers compute alike (module docstring).

    Cameras and keys are kept as the very same ObjectState objects, so `frame.camera` still is
    one of `frame.objects` (the exporter relies on that identity)."""
    engine: list[ObjectState] = []
    mitsuba: list[ObjectState] = []
    notes: list[str] = []
    dropped_specular = False
    for s in frame.objects:
        g = s.obj.geometry
        if isinstance(g, ir.Light):
            engine.append(_scaled_light(s, 1.0 / math.pi))
            mitsuba.append(s)
        elif isinstance(g, ir.Camera | ir.Key):
            engine.append(s)
            mitsuba.append(s)
        else:
            surf = _matched_surface(s.surface)
            dropped_specular |= surf != s.surface
            m = s if surf == s.surface else dataclasses.replace(s, surface=surf)
            engine.append(m)
            mitsuba.append(m)
            if s.exists and _emission(surf) and isinstance(g, ir.Plane):
                notes.append(f"object '{s.obj.name}': Mitsuba's area emitter is one-sided, the engine's "
                             "emission two-sided: the plane's back side differs")
    if dropped_specular:
        notes.append("matched mode: specular terms set to zero (diffuse only)")
    if float(max(frame.ambient)) > 0.0:
        notes.append("matched mode: ambient light set to black")
    black = (0.0, 0.0, 0.0)
    return MatchedFrames(dataclasses.replace(frame, objects=tuple(engine), ambient=black),
                         dataclasses.replace(frame, objects=tuple(mitsuba), ambient=black), tuple(notes))


def _emission(blend: SurfaceBlend) -> bool:
    states = (blend.a,) if blend.b is None else (blend.a, blend.b)
    return any(max(st.emission) > 0.0 for st in states)


# --------------------------------------------------------------------------- the two renders


def render_matched_engine(frame: FrameState, size: tuple[int, int], spp: int, *,
                          base_dir: Path | None = None, seed: int = 0) -> NDArray[np.float32]:
    """The engine's half: render_phong with inverse-square falloff (frame from matched_frames)."""
    from fdd_engine.render.phong import PhongOptions, render_phong

    options = PhongOptions(spp=spp, falloff="inverse-square", base_dir=base_dir, seed=seed)
    return render_phong(frame, size[0], size[1], options)


def _shapes(tree: Node) -> list[Node]:
    return [v for k, v in tree.items() if k != "type" and isinstance(v, dict) and "bsdf" in v]


def _emission_passes(tree: Node) -> list[Node]:
    """[lit scene without area emitters, area emitters over black BSDFs], or [tree] if none emit."""
    if not any("emitter" in s for s in _shapes(tree)):
        return [tree]
    lit = copy.deepcopy(tree)
    for s in _shapes(lit):
        s.pop("emitter", None)
    glow: Node = {}
    for key, value in tree.items():
        if isinstance(value, dict) and value.get("type") == "point":
            continue  # point lights: their light is in the lit pass
        if isinstance(value, dict) and "bsdf" in value:
            value = dict(value, bsdf={"type": "diffuse", "reflectance": rgb((0.0, 0.0, 0.0))})
        glow[key] = value
    return [lit, glow]


def _stratified(tree: Node, spp: int) -> Node:
    out = dict(tree)
    sensor = dict(out["sensor"])
    sensor["sampler"] = {"type": "stratified", "sample_count": int(spp), "jitter": True}
    out["sensor"] = sensor
    return out


def mitsuba_image(frame: FrameState, size: tuple[int, int], spp: int, variant: str, *,
                  base_dir: Path | None = None, exporter: Exporter | None = None, seed: int = 0,
                  resources_dir: str | None = None) -> tuple[NDArray[np.float32], list[str]]:
    """Mitsuba's half: the exporter's scene (direct integrator, box filter, stratified sampler)
    rendered under `variant`; returns the linear image and the exporter's notes."""
    from fdd_engine.export.mitsuba_runtime import render_dict

    build = exporter or build_scene
    export = build(frame, size=size, spp=spp, integrator="direct", rfilter="box", base_dir=base_dir,
                   resources_dir=resources_dir)
    tree = _stratified(export.scene, spp)
    passes = _emission_passes(tree)
    total: NDArray[np.float32] | None = None
    for p in passes:
        img = render_dict(to_load_dict(p), variant, seed=seed)
        total = img if total is None else total + img
    assert total is not None
    notes = list(export.notes)
    if len(passes) > 1:
        notes.append("emission: compared as seen directly (Mitsuba rendered without area lights lighting "
                     "other surfaces, which the engine's emission does not do)")
    return total, notes


# --------------------------------------------------------------------------- metrics


def exposure_for(a: NDArray[np.floating], b: NDArray[np.floating]) -> float:
    """One factor for both linear images: the brighter's EXPOSURE_PERCENTILE max-channel value
    goes to EXPOSURE_TARGET (1 when both are black)."""
    level = max(float(np.percentile(np.max(x, axis=2), EXPOSURE_PERCENTILE)) for x in (a, b))
    if not (level > 0.0 and math.isfinite(level)):
        level = max(float(np.max(a)), float(np.max(b)))
    return EXPOSURE_TARGET / level if level > 0.0 and math.isfinite(level) else 1.0


def display_values(linear: NDArray[np.floating], exposure: float) -> NDArray[np.float32]:
    """sRGB display values in [0, 1] of exposure · linear (clipped), what PSNR and FLIP see."""
    from fdd_engine.render.image import linear_to_srgb

    return linear_to_srgb(np.nan_to_num(np.asarray(linear, dtype=np.float64) * exposure)).astype(np.float32)


def psnr(a: NDArray[np.floating], b: NDArray[np.floating], peak: float = 1.0) -> float:
    mse = float(np.mean((np.asarray(a, np.float64) - np.asarray(b, np.float64)) ** 2))
    if mse <= 0.0:
        return PSNR_CAP_DB
    return min(PSNR_CAP_DB, 10.0 * math.log10(peak * peak / mse))


def flip(reference: NDArray[np.float32], test: NDArray[np.float32]) -> tuple[float, NDArray[np.float32]]:
    """Mean LDR FLIP and its magma-coloured error map (sRGB values in [0, 1])."""
    import flip_evaluator

    emap, mean, _ = flip_evaluator.evaluate(np.ascontiguousarray(reference, dtype=np.float32),
                                            np.ascontiguousarray(test, dtype=np.float32), "LDR")
    return float(mean), np.asarray(emap, dtype=np.float32)


@dataclass
class Comparison:
    psnr: float
    mean_abs_error: float
    flip: float
    exposure: float
    reference: NDArray[np.float32]
    """Mitsuba, display values."""
    test: NDArray[np.float32]
    """Engine, display values."""
    flip_map: NDArray[np.float32]


def compare(engine: NDArray[np.floating], mitsuba: NDArray[np.floating],
            exposure: float | None = None) -> Comparison:
    """Metrics on the display values of both linear images (Mitsuba is FLIP's reference)."""
    if engine.shape != mitsuba.shape:
        raise ValueError(f"image shapes differ: engine {engine.shape}, Mitsuba {mitsuba.shape}")
    k = exposure_for(engine, mitsuba) if exposure is None else float(exposure)
    test, ref = display_values(engine, k), display_values(mitsuba, k)
    mean_flip, fmap = flip(ref, test)
    return Comparison(psnr(ref, test), float(np.mean(np.abs(ref.astype(np.float64) - test))), mean_flip, k,
                      ref, test, fmap)


# --------------------------------------------------------------------------- the whole check


@dataclass(frozen=True)
class CrosscheckOptions:
    size: tuple[int, int] = DEFAULT_SIZE
    spp: int = DEFAULT_SPP
    """Samples per pixel of both renderers (rounded up to a square: both stratify on a grid)."""
    threshold_db: float = DEFAULT_THRESHOLD_DB
    exposure: float | None = None
    """None: exposure_for picks it."""
    variant: str | None = None
    """None: mitsuba_runtime.choose_variant()."""
    base_dir: Path | None = None
    seed: int = 0


@dataclass
class CrosscheckResult:
    time: float
    psnr: float
    mean_abs_error: float
    flip: float
    variant: str
    threshold_db: float
    size: tuple[int, int]
    spp: int
    exposure: float
    notes: list[str] = field(default_factory=list)
    black: bool = False
    """Both images black: nothing was compared, so the check does not pass."""
    engine_linear: NDArray[np.float32] | None = field(default=None, repr=False)
    mitsuba_linear: NDArray[np.float32] | None = field(default=None, repr=False)
    comparison: Comparison | None = field(default=None, repr=False)
    paths: dict[str, str] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return not self.black and self.psnr >= self.threshold_db

    def to_json(self) -> dict[str, Any]:
        return {"time": self.time, "psnr": round(self.psnr, 4), "mean_abs_error": self.mean_abs_error,
                "flip": self.flip, "variant": self.variant, "threshold_db": self.threshold_db,
                "passed": self.passed, "size": list(self.size), "spp": self.spp, "exposure": self.exposure,
                "black": self.black, "notes": list(self.notes), "paths": dict(self.paths)}


def square_spp(spp: int) -> int:
    if spp < 1:
        raise ValueError(f"spp must be >= 1, got {spp}")
    return math.ceil(math.sqrt(spp)) ** 2


def crosscheck(frame: FrameState, options: CrosscheckOptions = CrosscheckOptions(), *,
               exporter: Exporter | None = None) -> CrosscheckResult:
    """Render `frame` both ways in matched mode and compare; `exporter` replaces build_scene (tests
    inject a deliberately wrong one to prove the check fails)."""
    from fdd_engine.export.mitsuba_runtime import choose_variant

    w, h = options.size
    if w < 1 or h < 1:
        raise ValueError(f"image size must be at least 1x1, got {w}x{h}")
    spp = square_spp(options.spp)
    variant = options.variant or choose_variant()
    matched = matched_frames(frame)
    ours = render_matched_engine(matched.engine, (w, h), spp, base_dir=options.base_dir, seed=options.seed)
    theirs, export_notes = mitsuba_image(matched.mitsuba, (w, h), spp, variant, base_dir=options.base_dir,
                                         exporter=exporter, seed=options.seed)
    cmp = compare(ours, theirs, options.exposure)
    black = float(np.max(ours)) <= 0.0 and float(np.max(theirs)) <= 0.0
    notes = [*matched.notes, *export_notes]
    if black:
        notes.append("both images are black (nothing lit or visible): nothing was compared")
    return CrosscheckResult(float(frame.time), cmp.psnr, cmp.mean_abs_error, cmp.flip, variant,
                            float(options.threshold_db), (w, h), spp, cmp.exposure, notes, black,
                            ours, theirs, cmp)


# --------------------------------------------------------------------------- files


HEATMAP_GAIN = 10.0
"""The difference heat-map shows |engine - Mitsuba| (display values, max over channels) × this."""


def heatmap(reference: NDArray[np.floating], test: NDArray[np.floating], gain: float = HEATMAP_GAIN
            ) -> NDArray[np.float32]:
    """|difference| magnified, coloured black -> red -> yellow -> white (display values)."""
    d = np.clip(np.max(np.abs(np.asarray(reference, np.float64) - test), axis=2) * gain, 0.0, 1.0)
    ramp = [np.clip(3.0 * d - k, 0.0, 1.0) for k in (0.0, 1.0, 2.0)]
    return np.stack(ramp, axis=-1).astype(np.float32)


def write_outputs(result: CrosscheckResult, folder: str | os.PathLike[str], stem: str = "crosscheck"
                  ) -> dict[str, str]:
    """engine/mitsuba PNGs (the compared display values), their linear EXRs, the difference heat-map
    and FLIP's error map; every file written atomically. Returns {role: path}."""
    from fdd_engine.render.image import srgb_to_linear, write_image

    cmp = result.comparison
    if cmp is None or result.engine_linear is None or result.mitsuba_linear is None:
        raise ValueError("the result holds no images")
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    items: dict[str, NDArray[np.floating]] = {
        "engine": srgb_to_linear(cmp.test), "mitsuba": srgb_to_linear(cmp.reference),
        "engine_exr": result.engine_linear, "mitsuba_exr": result.mitsuba_linear,
        "diff": srgb_to_linear(heatmap(cmp.reference, cmp.test)), "flip": srgb_to_linear(cmp.flip_map)}
    paths: dict[str, str] = {}
    for role, pixels in items.items():
        name = f"{stem}_{role[:-4]}.exr" if role.endswith("_exr") else f"{stem}_{role}.png"
        paths[role] = os.fspath(write_image(out / name, pixels))
    result.paths = paths
    return paths
