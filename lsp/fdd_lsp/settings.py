"""The server's settings: one object, read from the client's `workspace/configuration` (section `fdd`).

Every feature (the hover images too) reads `server.settings`; `from_json` is the only place that
knows the JSON shape, and it refuses values of the wrong type instead of guessing.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

SECTION = "fdd"


@dataclass(frozen=True)
class Settings:
    #: hover images: the timeline strip and the path view, in pixels
    hover_timeline_size: tuple[int, int] = (480, 72)
    hover_path_size: tuple[int, int] = (320, 200)
    #: inlay hints: parameter names in classic positional lists, and each state's world position
    inlay_parameter_names: bool = True
    inlay_positions: bool = True
    #: documents larger than this (characters) are not analysed: one diagnostic says so
    max_file_size: int = 2_000_000

    @staticmethod
    def from_json(d: dict[str, Any] | None) -> Settings:
        """Settings from the client's `fdd` section; a missing key keeps its default."""
        if d is None:
            return Settings()
        if not isinstance(d, dict):
            raise ValueError(f"fdd settings must be an object, got {type(d).__name__}")
        base = Settings()
        kw: dict[str, Any] = {}
        hover = d.get("hover", {})
        inlay = d.get("inlayHints", {})
        _pair(kw, "hover_timeline_size", hover, "timelineSize")
        _pair(kw, "hover_path_size", hover, "pathSize")
        _bool(kw, "inlay_parameter_names", inlay, "parameterNames")
        _bool(kw, "inlay_positions", inlay, "positions")
        if "maxFileSize" in d:
            v = d["maxFileSize"]
            if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
                raise ValueError(f"fdd.maxFileSize must be a positive whole number, got {v!r}")
            kw["max_file_size"] = v
        return Settings(**{f.name: kw.get(f.name, getattr(base, f.name)) for f in fields(Settings)})


def _pair(kw: dict, key: str, d: dict, name: str) -> None:
    if name in d:
        v = d[name]
        if (
            not isinstance(v, list | tuple)
            or len(v) != 2
            or not all(isinstance(x, int) and not isinstance(x, bool) and 8 <= x <= 4096 for x in v)
        ):
            raise ValueError(f"fdd.hover.{name} must be [width, height] in pixels (8..4096), got {v!r}")
        kw[key] = (v[0], v[1])


def _bool(kw: dict, key: str, d: dict, name: str) -> None:
    if name in d:
        v = d[name]
        if not isinstance(v, bool):
            raise ValueError(f"fdd.inlayHints.{name} must be true or false, got {v!r}")
        kw[key] = v
