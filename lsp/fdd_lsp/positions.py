"""Spans (0-based lines, code-point columns) to LSP positions in the negotiated encoding, and back.

pygls negotiates the encoding (UTF-16 unless the client offers UTF-8 or UTF-32) and gives each
document a `PositionCodec`; every feature converts through these two functions, never by hand.
"""

from __future__ import annotations

from collections.abc import Sequence

from lsprotocol import types
from pygls.workspace.position_codec import PositionCodec

from fdd_lang.span import Pos, Span


def _line(lines: Sequence[str], i: int) -> str:
    return lines[i].rstrip("\r\n") if 0 <= i < len(lines) else ""


def to_client_position(lines: Sequence[str], pos: Pos, codec: PositionCodec) -> types.Position:
    text = _line(lines, pos.line)
    return types.Position(pos.line, codec.client_num_units(text[: pos.character]))


def span_to_range(lines: Sequence[str], span: Span, codec: PositionCodec) -> types.Range:
    """The LSP range of `span` in a document whose lines are `lines`."""
    start = to_client_position(lines, span.start, codec)
    return types.Range(start, to_client_position(lines, span.end, codec))


def from_client_position(lines: Sequence[str], position: types.Position, codec: PositionCodec) -> Pos:
    """A client position as (line, code-point column); past the end clamps to the end."""
    p = codec.position_from_client_units(lines, position)
    return Pos(p.line, p.character)
