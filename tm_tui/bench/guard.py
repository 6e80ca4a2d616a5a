"""Guard figures: what ``tm-tui guard`` adds to each line a client sends (the issue's budget: at
most 5 ms a line on top of the wire time).

The same lines go to the virtual arm twice, through the real ``Link``: straight to its pty, and
through a guard holding that pty, over loopback TCP (raw and RFC 2217). No line-rate pacing, and
moves 10^6 times faster than the real arm, so what differs is the guard's own time: reading the
client's line, parsing and checking it (a @STEP's path through ``core.safety``), the second
link, and writing the reply back.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from tm_tui.bench import Figure, median_time

BUDGET_MS = 5.0
SPEEDUP = 1e6


def _lines(link, profile):
    """One @READ, and a @STEP to and fro (a small trunk move, safe from home)."""
    from tm_tui.protocol.commands import encode_read, encode_step

    read = encode_read()
    steps = [encode_step(240, (40, 0, 0, 0, 0, 0)), encode_step(240, (-40, 0, 0, 0, 0, 0))]
    turn = [0]

    def do_read() -> None:
        link.transact(read, expect_lines=2, timeout=5)

    def do_step() -> None:
        link.transact(steps[turn[0]], expect_lines=1, timeout=5)
        turn[0] ^= 1

    return do_read, do_step


def _times(url: str, profile, number: int) -> tuple[float, float]:
    from tm_tui.protocol.link import Link

    with Link.open(url) as link:
        do_read, do_step = _lines(link, profile)
        return median_time(do_read, number=number), median_time(do_step, number=number)


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.core.arm import default_profile
    from tm_tui.emulator import start_virtual_arm
    from tm_tui.guard import Endpoint, GuardConfig, start_guard

    profile = default_profile()
    number = 20 if quick else 100
    with start_virtual_arm(profile, speedup=SPEEDUP) as arm:
        direct_read, direct_step = _times(arm.port, profile, number)
    figures = [
        Figure("@READ round trip straight to the arm's pty", direct_read * 1e3, "ms"),
        Figure("@STEP round trip straight to the arm's pty", direct_step * 1e3, "ms"),
    ]
    with tempfile.TemporaryDirectory() as tmp, start_virtual_arm(profile, speedup=SPEEDUP) as arm:
        config = GuardConfig(
            port=arm.port,
            endpoints=[Endpoint("127.0.0.1", 0, rfc2217=False), Endpoint("127.0.0.1", 0)],
            log_path=Path(tmp) / "lab.log",
            timing_scale=1 / SPEEDUP,
        )
        with start_guard(config, profile) as guard:
            for url in guard.urls:
                kind = "RFC 2217" if url.startswith("rfc2217") else "raw TCP"
                read, step = _times(url, profile, number)
                figures += [
                    Figure(
                        f"@READ through the guard ({kind}): added per line",
                        (read - direct_read) * 1e3,
                        "ms",
                        BUDGET_MS,
                    ),
                    Figure(
                        f"@STEP through the guard ({kind}, path checked): added per line",
                        (step - direct_step) * 1e3,
                        "ms",
                        BUDGET_MS,
                    ),
                ]
    return figures
