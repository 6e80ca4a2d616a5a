"""The Waypoints bench runs and reports its figures (their values are for people, not asserted)."""

import math

from tm_tui.bench import waypoints


async def test_waypoints_figures_are_measured(journal_folder):
    figures = await waypoints._headless(quick=True)
    names = " ".join(f.name for f in figures)
    assert "grid edit, 53 waypoints" in names and "animation frame" in names
    assert "joint chart" in names
    assert all(f.value > 0 and math.isfinite(f.value) for f in figures)


def test_the_long_program_is_made_without_the_checkout_too(monkeypatch, tmp_path):
    # an installed tm-tui has no programs/ folder, and `tm-tui bench` runs from any folder
    from tm_tui.core.safety import check_program
    from tm_tui.workbench.session import Session

    session = Session()
    monkeypatch.setattr(waypoints, "EXAMPLE", tmp_path / "missing.toml")
    made = waypoints._long_program(session)
    assert len(made.waypoints) == session.profile.program_steps
    assert check_program(session.profile, made.waypoints).ok
