"""tm-tui check / compile / send with line moves, as a user runs them; send against the
virtual arm over a real pty."""

from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import tm
from tests.line_helpers import PROFILE, at_pose, stray_mm, tip
from tm_tui.core.line_move import piece_counts
from tm_tui.core.plan import plan_download
from tm_tui.core.program import Program, Waypoint, load_program, save_program
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.commands import QWriteRecord

SQUARE = Path(__file__).parents[1] / "programs" / "waypoints" / "square_on_the_table.toml"


@pytest.fixture
def arm():
    with start_virtual_arm(PROFILE, speedup=400) as server:
        yield server


def write(tmp_path, *rows):
    path = tmp_path / "p.toml"
    save_program(Program("test", PROFILE.name, 240, (Waypoint.home(), *rows)), path)
    return path


def test_the_example_square_passes_check_and_says_how_each_line_is_cut():
    out = tm("check", SQUARE).stdout
    assert "ok: safe to run" in out
    assert "line move 3 -> 4: 100 mm at 25 mm/s in 3 pieces" in out
    assert "fits the arm's memory: 24 of 53 steps (14 waypoints" in out
    import json

    data = json.loads(tm("check", SQUARE, "--json").stdout)
    assert data["stored_steps"] == 24 and data["waypoints"][3]["move"] == "line"
    assert data["waypoints"][3]["stored_steps"] == 3


def test_send_runs_the_lines_piece_by_piece_and_the_wire_path_keeps_to_them(arm):
    program = load_program(SQUARE, PROFILE)
    tm("send", SQUARE, "--port", arm.port)
    incs = [
        [int(v) for v in line.decode().rstrip("\r")[6:].split(",")[1:7]]
        for line in arm.history
        if line.startswith(b"@STEP")
    ]
    counts = piece_counts(PROFILE, program)
    assert len(incs) == sum(counts)
    counters = np.cumsum([[0] * 6, *incs], axis=0)
    ends = np.cumsum(counts)  # counters[ends[i]] is the arrival at waypoint i + 1
    rows = program.waypoints
    for i, wp in enumerate(rows):
        if wp.is_line:
            path = counters[ends[i - 1] : ends[i] + 1]
            assert stray_mm(path, tip(rows[i - 1].q_deg), tip(wp.q_deg), 50) <= 1.0


def test_compile_offline_stores_each_piece_and_says_how_many_steps_each_line_takes(arm):
    proc = tm("compile", SQUARE, "--offline")
    assert len(proc.stdout.splitlines()) == 24
    assert "the line move to waypoint 4 takes 3 stored steps (steps 5..7)" in proc.stderr
    tm("send", SQUARE, "--port", arm.port, "--offline")
    planned = [
        QWriteRecord(s.step, s.speed, s.positions)
        for s in plan_download(PROFILE, load_program(SQUARE, PROFILE))
    ]
    assert arm.arm.memory == planned and len(planned) == 24


def test_send_refuses_a_line_through_a_singularity_and_sends_nothing(arm, tmp_path):
    path = write(tmp_path, at_pose(300, 0, 150, pitch=0, move="line"))
    proc = tm("send", path, "--port", arm.port, ok=(1,))
    assert "refusing to send it" in proc.stderr
    assert "straightens the elbow" in proc.stderr and "0 % of the way" in proc.stderr
    assert arm.history == []  # not a byte


def test_send_refuses_a_line_out_of_reach_and_sends_nothing(arm, tmp_path):
    a = at_pose(60, -150, 150)
    b = at_pose(60, 150, 150, move="line", current=a)
    path = write(tmp_path, a, b)
    proc = tm("send", path, "--port", arm.port, ok=(1,))
    assert "too close" in proc.stderr and "% of the way" in proc.stderr
    assert arm.history == []
    assert "REFUSED" in tm("check", path, ok=(1,)).stdout


def test_send_offline_refuses_a_program_whose_pieces_overflow_memory(arm, tmp_path):
    a, b = at_pose(220, -50, 30), at_pose(220, 50, 30, move="line")
    back = Waypoint(a.q_deg, 0.0, move="line")
    path = write(tmp_path, *([a, b, back] * 10))
    proc = tm("send", path, "--port", arm.port, "--offline", ok=(1,))
    assert "stored steps for 31 waypoints" in proc.stderr and arm.history == []


def test_compile_csv_has_the_move_type_and_a_lines_tip_speed():
    import csv
    import io

    rows = list(csv.DictReader(io.StringIO(tm("compile", SQUARE, "--csv").stdout)))
    assert [r["move"] for r in rows[1:4]] == ["joint", "line", "line"]
    assert rows[2]["tip_speed_mm_s"] == "25" and rows[2]["speed"] == ""
    assert rows[1]["tip_speed_mm_s"] == "" and rows[1]["speed"] == "190"
