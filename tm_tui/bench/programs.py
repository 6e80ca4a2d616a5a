"""Program figures: file load and save, the journal's fsynced write per edit, the timeline."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np

from tm_tui.bench import Figure, median_time


def _long_program(profile):
    """A program as long as the arm's memory: the worst case the grid and journal handle."""
    from tm_tui.core.program import Program, Waypoint

    rng = np.random.default_rng(7)
    rows = [Waypoint.home()]
    for _ in range(profile.program_steps - 1):
        q = [rng.uniform(j.min_deg, j.max_deg) for j in profile.joints]
        rows.append(Waypoint(tuple(q), float(rng.uniform(0, 70)), 190, "a note of some length"))
    return Program("bench", profile.name, 240, tuple(rows), "benchmark")


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.core.arm import default_profile
    from tm_tui.core.journal import Journal
    from tm_tui.core.plan import Timeline
    from tm_tui.core.program import ProgramEditor, dumps_program, loads_program

    profile = default_profile()
    prog = _long_program(profile)
    text = dumps_program(prog)
    n = 20 if quick else 200
    figures = [
        Figure(
            f"program load + validate ({len(prog)} waypoints)",
            median_time(lambda: loads_program(text, profile), number=n) * 1e3,
            "ms",
            20,
        ),
        Figure(
            f"program save text ({len(prog)} waypoints)",
            median_time(lambda: dumps_program(prog), number=n) * 1e3,
            "ms",
            10,
        ),
    ]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.toml"
        path.write_text(text)
        editor = ProgramEditor(prog, profile, path)
        journal = Journal(path, state_folder=Path(tmp) / "state")
        journal.attach(editor)
        flip = [0]

        def edit():  # one grid edit, journaled and fsynced: what a keypress costs
            flip[0] ^= 1
            editor.set_grip(1, 10.0 + flip[0])

        figures.append(
            Figure(
                f"edit + journal fsync ({len(prog)} waypoints)",
                median_time(edit, number=5 if quick else 40) * 1e3,
                "ms",
                30,
            )
        )
        journal.discard()
    tl = Timeline(profile, prog)
    ts = np.linspace(0, tl.duration, 1000)
    figures.append(
        Figure(
            "timeline sample (1000 frames)",
            median_time(lambda: tl.sample(ts), number=n) * 1e3,
            "ms",
            5,
        )
    )
    return figures
