"""Fixtures shared by several test modules."""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="module")
def mi() -> Any:
    """Mitsuba 3 on its scalar_rgb variant (always built); the test is skipped where it is missing."""
    mitsuba = pytest.importorskip("mitsuba")
    mitsuba.set_variant("scalar_rgb")
    return mitsuba
