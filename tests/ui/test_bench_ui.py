"""The UI benchmark runs and reports its figures (their values are for people, not asserted)."""

import argparse
import math

from tm_tui.bench import _pty, ui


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


def test_every_suite_imports_where_there_is_no_pty_module():
    """On Windows there is no fcntl, pty or termios: ``tm-tui bench`` still loads every suite
    (the pseudo-terminal figures import them only where they are used)."""
    import subprocess
    import sys

    code = (
        "import sys; sys.modules.update(fcntl=None, pty=None, termios=None); "
        "import importlib; from tm_tui.commands.bench import suites; "
        "[importlib.import_module('tm_tui.bench.' + s) for s in suites()]; print(len(suites()))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert int(out.stdout) >= 8


def test_the_pty_figures_say_why_they_are_skipped_on_windows(monkeypatch, capsys):
    from tm_tui.bench import Figure
    from tm_tui.commands import bench as command

    with monkeypatch.context() as m:
        m.setattr(_pty.os, "name", "nt")
        why = ui.pty_missing()
    assert "Windows" in why
    # the table shows the reason where the value would be, and never a miss
    skipped = Figure("tm-tui in a pseudo-terminal", float("nan"), "", target=1, skipped=why)
    assert skipped.meets_target is None
    monkeypatch.setattr(command.importlib, "import_module", lambda _: _Suite([skipped]))
    assert command.run(argparse.Namespace(only=["ui"], quick=True, json=False)) == 0
    assert f"skipped: {why}" in " ".join(capsys.readouterr().out.split())


class _Suite:
    def __init__(self, figures):
        self.figures = figures

    def run(self, quick: bool):
        return self.figures
