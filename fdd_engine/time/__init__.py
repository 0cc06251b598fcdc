"""Time: track evaluation and the space-time positioning algorithm (thesis chapter 2, B.2).

Evaluation at time t is a pure function of (IR, t): every call builds its own `EvalContext`, so
evaluating one object never disturbs another and nothing is cached in the IR or in globals.
docs/engine.md states every rule and each place we differ from the thesis.
"""

from fdd_engine.time.context import EvalContext, EvalError
from fdd_engine.time.scene import (
    DEFAULT_AMBIENT,
    FrameArrays,
    active_camera,
    ambient,
    default_camera,
    evaluate_frame,
    evaluate_frame_states,
    evaluate_frames,
    evaluate_objects,
    frame_times,
    scene_duration,
)
from fdd_engine.time.surfaces import surface_at
from fdd_lang.graph import evaluation_order, influences

__all__ = [
    "DEFAULT_AMBIENT",
    "EvalContext",
    "EvalError",
    "FrameArrays",
    "active_camera",
    "ambient",
    "default_camera",
    "evaluate_frame",
    "evaluate_frame_states",
    "evaluate_frames",
    "evaluate_objects",
    "evaluation_order",
    "frame_times",
    "influences",
    "scene_duration",
    "surface_at",
]
