"""tm-tui check / compile / send, run as a user runs them; send against the virtual arm."""

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from tm_tui.core.arm import default_profile
from tm_tui.core.program import Program, Waypoint, load_program, save_program
from tm_tui.core.steps import steps_from_joints

ROOT = Path(__file__).parents[1]
PROFILE = default_profile()
EXAMPLES = sorted((ROOT / "programs" / "waypoints").glob("*.toml"))
PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"


def tm(*args, ok=(0,), stdin=None):
    proc = subprocess.run(
        [sys.executable, "-m", "tm_tui", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
        input=stdin,
    )
    assert proc.returncode in ok, f"exit {proc.returncode}\n{proc.stderr}{proc.stdout}"
    return proc


def write(tmp_path, *rows, name="p.toml", speed=240):
    path = tmp_path / name
    save_program(Program("test", PROFILE.name, speed, (Waypoint.home(), *rows)), path)
    return path


# The serial lines written out by hand from TEACHMOVER.md, independently of tm_tui.protocol.


def hand_step_lines(program):
    prev = (0,) * 6
    out = []
    for i, wp in enumerate(program.waypoints):
        target = steps_from_joints(PROFILE, wp.q_deg, wp.grip_mm)
        rel = [t - p for t, p in zip(target, prev, strict=True)]
        out.append(f"@STEP {program.speed_of(i)}," + ",".join(map(str, rel)))
        prev = target
    return out


def hand_qwrite_lines(program):
    out = []
    for i, wp in enumerate(program.waypoints):
        pos = [v & 0xFFFF for v in steps_from_joints(PROFILE, wp.q_deg, wp.grip_mm)]
        lo = [v % 256 for v in pos]
        hi = [v // 256 for v in pos]
        words = [
            i + 1,
            (255 - program.speed_of(i)) * 256 + 1,
            lo[1] * 256 + lo[0],
            lo[3] * 256 + lo[2],
            lo[5] * 256 + lo[4],
            hi[1] * 256 + hi[0],
            hi[3] * 256 + hi[2],
            hi[5] * 256 + hi[4],
        ]
        out.append("@QWRITE " + ",".join(map(str, words)))
    return out


# --- check -------------------------------------------------------------------------------------


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_passes_check(path):
    out = json.loads(tm("check", path, "--json").stdout)
    assert out["ok"] and out["fits_memory"]
    assert all(w["kind"] == "ok" for w in out["waypoints"])
    assert all(s["kind"] == "ok" for s in out["segments"])
    assert out["waypoints"][0]["pose"]["x_mm"] == pytest.approx(452.1)


def test_check_text_summarises_the_program():
    text = tm("check", PICK).stdout
    assert "Pick and place: 9 waypoints" in text
    assert "fits the arm's memory: 9 of 53 steps" in text and "ok: safe to run" in text


def test_check_fails_a_waypoint_in_the_table(tmp_path):
    # shoulder down 35 deg, hand pointing down: the tip would be below the table top
    path = write(tmp_path, Waypoint((0, -35, 0, -55, 0), 0))
    proc = tm("check", path, "--json", ok=(1,))
    out = json.loads(proc.stdout)
    assert not out["ok"] and out["waypoints"][1]["kind"] != "ok"
    text = tm("check", path, ok=(1,)).stdout
    assert "FAILED" in text


def test_check_a_bad_file_exits_2_naming_file_line_and_key(tmp_path):
    path = write(tmp_path, Waypoint((0, 20, -40, 0, 0), 10))
    text = path.read_text().replace("elbow_deg = -40.0", "elbow_deg = 40.0")
    path.write_text(text)
    proc = tm("check", path, ok=(2,))
    line = next(i for i, x in enumerate(text.splitlines(), 1) if x == "elbow_deg = 40.0")
    assert f"{path}, line {line}, key 'waypoint.2.elbow_deg'" in proc.stderr
    assert "outside its range -149..0" in proc.stderr


def test_check_says_when_a_program_is_too_long_for_memory(tmp_path):
    rows = [Waypoint((0, 20, -40, 20, 0), 10.0 + (i % 2)) for i in range(PROFILE.program_steps)]
    path = write(tmp_path, *rows)
    text = tm("check", path).stdout  # fine online: exit 0
    assert "too long for the arm's memory (54 waypoints, 53 steps)" in text


# --- compile -----------------------------------------------------------------------------------


def test_compile_prints_the_online_step_lines():
    program = load_program(PICK, PROFILE)
    lines = tm("compile", PICK).stdout.splitlines()
    assert lines == hand_step_lines(program)
    assert lines[0] == "@STEP 240,0,0,0,0,0,0"  # waypoint 1: already home


def test_compile_offline_prints_qwrite_lines_and_run():
    program = load_program(PICK, PROFILE)
    lines = tm("compile", PICK, "--offline", "--run").stdout.splitlines()
    assert lines == [*hand_qwrite_lines(program), "@RUN"]


def test_compile_line_endings_for_a_serial_terminal():
    out = subprocess.run(
        [sys.executable, "-m", "tm_tui", "compile", str(PICK), "--eol", "cr"],
        capture_output=True,
        cwd=ROOT,
        check=True,
    ).stdout
    assert out.count(b"\r") == 9 and b"\n" not in out and out.endswith(b"\r")


def test_compile_refuses_a_program_too_long_for_memory(tmp_path):
    rows = [Waypoint((0, 20, -40, 20, 0), 10.0 + (i % 2)) for i in range(PROFILE.program_steps)]
    path = write(tmp_path, *rows)
    proc = tm("compile", path, "--offline", ok=(1,))
    assert proc.stdout == "" and "54 waypoints" in proc.stderr and "53 steps" in proc.stderr
    assert len(tm("compile", path).stdout.splitlines()) == 54  # online is fine


def test_compile_refuses_an_unsafe_program_and_prints_no_line(tmp_path):
    path = write(tmp_path, Waypoint((0, -35, 0, -55, 0), 0))
    proc = tm("compile", path, ok=(1,))
    assert proc.stdout == "" and "safety check" in proc.stderr


def test_compile_csv_is_the_grid():
    rows = list(csv.DictReader(io.StringIO(tm("compile", PICK, "--csv").stdout)))
    assert len(rows) == 9 and rows[0]["note"] == "home" and rows[3]["status"] == "ok"
    assert float(rows[2]["z_mm"]) == pytest.approx(15.0, abs=0.05)


@pytest.mark.parametrize(
    "args",
    [("compile", PICK, "--run"), ("compile", PICK, "--csv", "--offline"), ("compile", "nope.toml")],
)
def test_compile_bad_arguments_exit_2(args):
    assert tm(*args, ok=(2,)).stderr.strip()
