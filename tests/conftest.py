"""Fixtures shared by several test modules."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import HealthCheck, settings

# Property tests check what holds, not how fast: a loaded CI machine must not turn a slow example
# into a failure (speed lives in benchmarks/).
settings.register_profile("fdd", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("fdd")


@pytest.fixture(scope="module")
def mi() -> Any:
    """Mitsuba 3 on its scalar_rgb variant (always built). Mitsuba is a hard dependency: no skip."""
    import mitsuba

    mitsuba.set_variant("scalar_rgb")
    return mitsuba
