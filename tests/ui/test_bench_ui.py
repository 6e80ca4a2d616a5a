"""The UI benchmark runs and reports its figures (their values are for people, not asserted)."""

import math

from tm_tui.bench import ui


async def test_headless_figures_are_measured():
    figures = await ui._headless(quick=True)
    names = [f.name for f in figures]
    assert any("redraw all views at 160x50" in n for n in names)
    assert any("key press to updated screen" in n for n in names)
    assert all(f.value > 0 and math.isfinite(f.value) for f in figures)


def test_tm_tui_starts_in_a_real_pty_and_quits_on_q():
    # python -m tm_tui in a pseudo-terminal, as a user starts it: first frame, memory, idle CPU
    # on every tab (figures only, never asserted: they depend on the machine)
    first_s, rss_mb, cpu = ui._one_start(idle_seconds=0.3, measure_idle=True)
    assert 0 < first_s < 20 and rss_mb > 10 and cpu is not None
    assert list(cpu) == ["Command", "D-H Assist", "Waypoints", "Serial"]
    assert all(c >= 0 for c in cpu.values())
