"""A line move as the virtual arm receives it over a real pty: the executed path, from the
@STEP increments on the wire through the forward kinematics, keeps to the straight line."""

from functools import partial

import numpy as np
import pytest

from tests.line_helpers import PROFILE, random_lines, stray_mm, tip
from tm_tui.core.line_move import executed_steps
from tm_tui.core.program import Program, Waypoint
from tm_tui.core.safety import check_move
from tm_tui.protocol.operations import ArmOperations, Timing

from .conftest import SPEEDUP


def step_increments(wire) -> list[tuple[int, ...]]:
    out = []
    for line in wire.sent():
        if line.startswith(b"@STEP"):
            numbers = line[5:].strip().decode().split(",")
            out.append(tuple(int(v) for v in numbers[1:7]))
    return out


@pytest.mark.parametrize("a, b", random_lines(5, seed=2))
def test_the_executed_path_on_the_wire_keeps_within_the_tolerance_of_the_line(
    a, b, link, wire, server
):
    ops = ArmOperations(
        link,
        PROFILE,
        partial(check_move, PROFILE),  # the real safety check, on every piece
        timing=Timing(margin_s=0.5, time_scale=1 / SPEEDUP),
    )
    program = Program("t", PROFILE.name, 240, (Waypoint.home(), a, b))
    rows = executed_steps(PROFILE, program)
    ops.run_sequence(rows[1:], speed=rows[0].speed)
    incs = step_increments(wire)
    assert len(incs) == len(rows) >= 4  # home, the joint move to a, two pieces or more
    counters = np.cumsum(np.array([(0,) * 6, *incs]), axis=0)  # the arm started at zero
    assert tuple(counters[-1]) == server.arm.counters
    line = counters[2:]  # from the arrival at a to the end of the line
    stray = stray_mm(line, tip(a.q_deg), tip(b.q_deg))
    assert stray <= PROFILE.lines.tolerance_mm
    # and the same moves as joint moves would not keep to it: the line was needed
    direct = stray_mm(line[[0, -1]], tip(a.q_deg), tip(b.q_deg))
    assert direct > stray


def test_each_piece_is_sent_only_after_the_reply_to_the_one_before(link, wire, server):
    ((a, b),) = random_lines(1, seed=7)
    ops = ArmOperations(
        link, PROFILE, partial(check_move, PROFILE), timing=Timing(time_scale=1 / SPEEDUP)
    )
    rows = executed_steps(PROFILE, Program("t", PROFILE.name, 240, (Waypoint.home(), a, b)))
    ops.run_sequence(rows[1:], speed=rows[0].speed)
    kinds = [k for k, d, _ in wire.events if k == "rx" or d.startswith(b"@STEP")]
    steps = [i for i, k in enumerate(kinds) if k == "tx"]
    # between two @STEP lines the arm's reply came back: one command in flight at a time
    assert all(kinds[i + 1] == "rx" for i in steps[:-1])
