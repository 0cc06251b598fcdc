"""Fixtures shared by several test modules."""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="module")
def mi() -> Any:
    """Mitsuba 3 (a hard dependency) on its scalar_rgb variant, which every build has."""
    import mitsuba

    mitsuba.set_variant("scalar_rgb")
    return mitsuba
