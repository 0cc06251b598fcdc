"""Diagnostics: what the checker says about a file, with a stable code and an exact range.

Every code is listed, with its meaning and an example, in docs/diagnostics.md. Codes are stable:
E1xx syntax, E2xx names / generators / parameters, E3xx tracks and time, E4xx files and values,
W5xx warnings.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

from fdd_lang.span import Span

#: Other places a diagnostic concerns (the earlier of two overlapping states, each step of a
#: cycle): (span, what that place is), shown by editors as related information.
Related = tuple[tuple[Span, str], ...]


class Severity(StrEnum):
    ERROR = "error"
    WARNING = "warning"
    INFO = "info"
    HINT = "hint"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    severity: Severity
    code: str
    message: str
    span: Span
    related: Related = ()

    @property
    def is_error(self) -> bool:
        return self.severity is Severity.ERROR

    def to_json(self) -> dict:
        return {"file": self.span.file, "severity": self.severity.value, "code": self.code,
                "message": self.message,
                "range": {"start": {"line": self.span.start.line, "character": self.span.start.character},
                          "end": {"line": self.span.end.line, "character": self.span.end.character}}}


def error(code: str, message: str, span: Span, related: Related = ()) -> Diagnostic:
    return Diagnostic(Severity.ERROR, code, message, span, related)


def warning(code: str, message: str, span: Span, related: Related = ()) -> Diagnostic:
    return Diagnostic(Severity.WARNING, code, message, span, related)


# The registry of codes: one place, so docs and tests can be checked against it.
CODES: dict[str, str] = {
    # syntax (parser)
    "E101": "unexpected token",
    "E102": "unexpected character",
    "E103": "unexpected end of file",
    "E104": "unterminated string or comment",
    # names, generators, parameters (lowering and checks)
    "E201": "unknown generator or primitive",
    "E202": "unknown displacement generator",
    "E203": "unknown texture",
    "E204": "wrong number of parameters",
    "E205": "wrong kind of parameter",
    "E206": "undefined constant",
    "E207": "no such parameter for a parameter track",
    "E208": "parameter cannot vary over time",
    "E209": "parameter track value of the wrong type",
    "E210": "undefined object name",
    "E211": "duplicate name",
    "E212": "reference to an object of the wrong kind",
    "E213": "cycle in parenting",
    "E214": "cycle in positioning or aiming (causality)",
    # tracks and time
    "E301": "state starts after it ends (ta > tb)",
    "E302": "states overlap",
    "E303": "states not sorted by time",
    "E304": "unknown interpolation (only C0 and C1)",
    "E305": "state velocity out of range",
    "E306": "bad scene setting",
    "E307": "time-variate value invalid between states",
    # files and values
    "E401": "include file not found",
    "E402": "include cycle",
    "E403": "picture file not found",
    "E404": "size must be positive",
    "E405": "number is not finite (NaN or infinity)",
    "E406": "file refused (outside the project, not a regular file, or too large)",
    # warnings
    "W501": "no light for a Phong render",
    "W502": "look-at is vertical: up-vector undefined",
    "W503": "state after the scene's end",
    "W504": "unused key",
}
