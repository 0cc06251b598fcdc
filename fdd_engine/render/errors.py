"""The renderers' error: a frame that cannot be rendered as given, with the source position."""

from __future__ import annotations

from fdd_lang import ir
from fdd_lang.span import NO_SPAN

__all__ = ["RenderError", "where"]


class RenderError(ValueError):
    """A frame cannot be rendered as given (bad texture, unreadable picture); message has a position."""


def where(state: ir.SurfaceState) -> str:
    """'file:line:col: ' (1-based) of the state, or '' for a state without a source position."""
    sp = state.span
    if sp == NO_SPAN:
        return ""
    return f"{sp.file}:{sp.start.line + 1}:{sp.start.character + 1}: "
