"""The .tmc export: a program's serial lines, with the profile's command symbol."""

from dataclasses import replace

import pytest

from tm_tui.core.arm import default_profile
from tm_tui.core.program import Program, ProgramTooLongError, Waypoint
from tm_tui.core.steps import steps_from_joints
from tm_tui.protocol.commands import QWriteRecord
from tm_tui.protocol.tmc import download_lines, join_lines, online_lines

PROFILE = default_profile()
A = Waypoint((10, 20, -30, 5, 0), 12.5, 140)
PROG = Program("t", PROFILE.name, 200, (Waypoint.home(), A))


def test_online_lines_start_from_the_given_counters():
    lines = online_lines(PROFILE, PROG, start_steps=(5, 0, 0, 0, 0, -3))
    target = steps_from_joints(PROFILE, A.q_deg, A.grip_mm)
    assert lines == ["@STEP 200,-5,0,0,0,0,3", "@STEP 140," + ",".join(map(str, target))]


def test_lines_use_the_profiles_command_symbol():
    other = replace(PROFILE, serial=replace(PROFILE.serial, command_symbol="B"))
    assert all(x.startswith("BSTEP ") for x in online_lines(other, PROG))
    lines = download_lines(other, PROG, run=True)
    assert lines[-1] == "BRUN" and lines[0].startswith("BQWRITE 1,")


def test_download_lines_decode_back_to_the_targets():
    lines = download_lines(PROFILE, PROG)
    rec = QWriteRecord.from_words([int(v) for v in lines[1].split(" ")[1].split(",")])
    assert rec.step == 2 and rec.speed == 140
    assert rec.positions == steps_from_joints(PROFILE, A.q_deg, A.grip_mm)


def test_download_refuses_a_program_memory_cannot_hold():
    small = replace(PROFILE, program_steps=1)
    with pytest.raises(ProgramTooLongError):
        download_lines(small, PROG)


def test_join_lines_ends_every_line():
    assert join_lines(["@READ", "@RUN"], "cr") == "@READ\r@RUN\r"
    assert join_lines(["@READ"], "crlf") == "@READ\r\n"
