"""The Waypoints bench runs and reports its figures (their values are for people, not asserted)."""

import math

from tm_tui.bench import waypoints


async def test_waypoints_figures_are_measured(journal_folder):
    figures = await waypoints._headless(quick=True)
    names = " ".join(f.name for f in figures)
    assert "grid edit, 53 waypoints" in names and "animation frame" in names
    assert "joint chart" in names
    assert all(f.value > 0 and math.isfinite(f.value) for f in figures)
