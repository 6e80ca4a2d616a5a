"""Protocol figures: a 20-step download at 9600 baud against its wire-time limit, start-up, and
the round trip of one @READ.

The download runs through the real ``Link`` against the virtual arm with line-rate pacing (each
character takes 10/9600 s each way, as on the real cable), so the only time above the limit is
the host's own: encoding, the serial layer, and the short silence that ends the @QDUMP readback.
"""

from __future__ import annotations

import statistics
import time

from tm_tui.bench import Figure, median_time

STEPS = 20
BAUD = 9600


def _program(profile):
    """A 20-waypoint program spread over the workspace (deterministic)."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Waypoint:
        q_deg: tuple[float, ...]
        grip_mm: float
        speed: int | None = None

    wps = []
    for i in range(STEPS):
        f = (i % 7) / 6 - 0.5  # -0.5 .. 0.5
        q = tuple(0.8 * f * (j.max_deg if f > 0 else -j.min_deg) for j in profile.joints)
        wps.append(Waypoint(q, 10.0 + 3 * (i % 10), (140, 190, 240)[i % 3]))
    return wps


def download_figures(repeat: int) -> list[Figure]:
    from tm_tui.core.arm import default_profile
    from tm_tui.emulator import start_virtual_arm
    from tm_tui.protocol.link import Link
    from tm_tui.protocol.operations import ArmOperations

    profile = default_profile()
    wps = _program(profile)
    times, limits = [], []
    server = start_virtual_arm(profile, line_rate=True, baud=BAUD)
    with server, Link.open(server.port, BAUD) as link:
        ops = ArmOperations(link, profile, lambda start, end, **_: None)
        for _ in range(repeat):
            server.arm.clear_memory()
            report = ops.download(wps)
            if not report.ok:
                raise RuntimeError(f"download did not verify: {report.differences}")
            times.append(report.seconds)
            limits.append(report.wire_seconds)
    t, limit = statistics.median(times), statistics.median(limits)
    return [
        Figure(f"{STEPS}-step download + @QDUMP verify at {BAUD} baud", t, "s", 1.2 * limit),
        Figure("  wire-time limit of those bytes (bytes x 10 / baud)", limit, "s"),
        Figure("  download time / wire-time limit", t / limit, "x", 1.2),
    ]


def run(quick: bool = False) -> list[Figure]:
    from tm_tui.emulator import start_virtual_arm
    from tm_tui.protocol.commands import encode_read
    from tm_tui.protocol.link import Link

    starts = []
    for _ in range(5 if quick else 15):
        t0 = time.perf_counter()
        server = start_virtual_arm()
        starts.append(time.perf_counter() - t0)
        server.close()
    figures = [
        Figure("virtual arm start-up (pty + thread)", statistics.median(starts) * 1e3, "ms", 50)
    ]
    with start_virtual_arm() as server, Link.open(server.port) as link:
        line = encode_read()
        rt = median_time(
            lambda: link.transact(line, expect_lines=2, timeout=2), number=20 if quick else 200
        )
    figures.append(Figure("@READ round trip over a pty (no pacing)", rt * 1e3, "ms", 2))
    figures += download_figures(1 if quick else 3)
    return figures
