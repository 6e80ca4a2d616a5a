"""tm-tui check / compile / send, run as a user runs them; send against the virtual arm."""

import csv
import io
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.cli_helpers import tm
from tm_tui.core.arm import default_profile
from tm_tui.core.journal import Journal
from tm_tui.core.plan import plan_download, plan_moves
from tm_tui.core.program import Program, ProgramEditor, Waypoint, load_program, save_program
from tm_tui.core.steps import steps_from_joints
from tm_tui.emulator import start_virtual_arm
from tm_tui.protocol.commands import QWriteRecord

ROOT = Path(__file__).parents[1]
PROFILE = default_profile()
EXAMPLES = sorted((ROOT / "programs" / "waypoints").glob("*.toml"))
PICK = ROOT / "programs" / "waypoints" / "pick_and_place.toml"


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


def test_check_fails_a_program_whose_way_back_home_collides(tmp_path):
    # reached safely through a raised waypoint, but the straight move back home (MODE+RUN's
    # loop, and the next run's first move) would drag the wrist through the table
    path = write(
        tmp_path, Waypoint((8.2, 36, -121.1, 88.8, 0), 10), Waypoint((8.2, 6, -121.1, 88.8, 0), 10)
    )
    out = json.loads(tm("check", path, "--json", ok=(1,)).stdout)
    assert all(s["kind"] == "ok" for s in out["segments"])
    assert out["loop"]["kind"] == "collision" and "below the table" in out["loop"]["message"]
    text = tm("check", path, ok=(1,)).stdout
    assert "loop move 3 -> 1" in text and "FAILED (the loop move back home)" in text
    proc = tm("compile", path, "--offline", ok=(1,))
    assert proc.stdout == "" and "back home" in proc.stderr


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


# --- send, against the virtual arm over a real pty ------------------------------------------------


@pytest.fixture
def arm():
    with start_virtual_arm(PROFILE, speedup=400) as server:
        yield server


def sent(server, word):
    return [line.decode().rstrip("\r") for line in server.history if line[1:].startswith(word)]


def test_send_runs_online_exactly_the_compiled_lines(arm):
    program = load_program(PICK, PROFILE)
    proc = tm("send", PICK, "--port", arm.port)
    # what went over the wire is the .tmc text, line for line (the arm started at home)
    assert sent(arm, b"STEP") == tm("compile", PICK).stdout.splitlines()
    assert arm.arm.counters == plan_moves(PROFILE, program)[-1].target
    assert "send: 9/9 waypoint 9 (back up)" in proc.stderr and "done: 9 moves" in proc.stderr


def test_send_goes_home_first_from_wherever_the_arm_stands(arm):
    arm.arm.counters = (300, -200, 150, 40, 40, 500)
    program = load_program(PICK, PROFILE)
    tm("send", PICK, "--port", arm.port)
    steps = sent(arm, b"STEP")
    assert steps[0] == "@STEP 240,-300,200,-150,-40,-40,-500"
    assert steps[1:] == tm("compile", PICK).stdout.splitlines()[1:]
    assert arm.arm.counters == plan_moves(PROFILE, program)[-1].target


def test_send_refuses_when_the_way_home_from_where_the_arm_stands_collides(arm):
    # the arm was left low and folded: going straight home would drag the wrist on the table
    arm.arm.counters = steps_from_joints(PROFILE, (8.2, 6, -121.1, 88.8, 0), 10)
    proc = tm("send", PICK, "--port", arm.port, ok=(1,))
    assert "below the table" in proc.stderr and "nothing was sent" in proc.stderr
    assert sent(arm, b"STEP") == [] and sent(arm, b"READ")  # it looked, and moved nothing


def test_send_offline_downloads_verifies_and_runs(arm):
    path = ROOT / "programs" / "waypoints" / "stack_three_blocks.toml"
    program = load_program(path, PROFILE)
    proc = tm("send", path, "--port", arm.port, "--offline")
    planned = [QWriteRecord(s.step, s.speed, s.positions) for s in plan_download(PROFILE, program)]
    assert arm.arm.memory == planned
    assert arm.arm.counters == (0,) * 6  # a download moves nothing
    assert sent(arm, b"QWRITE") == tm("compile", path, "--offline").stdout.splitlines()
    assert "25 steps written and read back" in proc.stderr and "MODE+RUN" in proc.stderr
    tm("send", path, "--port", arm.port, "--offline", "--run")
    assert arm.arm.counters == planned[-1].positions
    assert sent(arm, b"RUN") == ["@RUN"]


def test_send_offline_reports_old_steps_left_in_memory(arm):
    old = [QWriteRecord(i, 200, (0, 0, 0, 0, 0, i)) for i in range(1, 15)]
    arm.arm.load_memory(old)
    proc = tm("send", PICK, "--port", arm.port, "--offline", ok=(1,))
    assert "MODE+CLEAR" in proc.stderr and "steps 10..14" in proc.stderr


def test_send_refuses_an_unsafe_program_and_sends_nothing(arm, tmp_path):
    path = write(tmp_path, Waypoint((0, -35, 0, -55, 0), 0))
    proc = tm("send", path, "--port", arm.port, ok=(1,))
    assert "refusing to send it" in proc.stderr and "waypoint 2" in proc.stderr
    assert arm.history == []  # not a byte


def test_send_refuses_a_download_too_long_for_memory(arm, tmp_path):
    rows = [Waypoint((0, 20, -40, 20, 0), 10.0 + (i % 2)) for i in range(PROFILE.program_steps)]
    proc = tm("send", write(tmp_path, *rows), "--port", arm.port, "--offline", ok=(1,))
    assert "53 steps" in proc.stderr and arm.history == []


def test_send_needs_a_port_and_a_real_one():
    assert "--port" in tm("send", PICK, ok=(2,)).stderr
    assert tm("send", PICK, "--port", "/dev/no-such-arm", ok=(1,)).stderr.strip()
    assert "--offline" in tm("send", PICK, "--port", "x", "--run", ok=(2,)).stderr


def test_ctrl_c_stops_after_the_move_under_way_and_sends_nothing_further(tmp_path):
    program = load_program(PICK, PROFILE)
    targets = [m.target for m in plan_moves(PROFILE, program)]
    with start_virtual_arm(PROFILE, speedup=20) as server:  # moves of 0.1..0.5 s
        proc = subprocess.Popen(
            [sys.executable, "-m", "tm_tui", "send", str(PICK), "--port", server.port],
            cwd=ROOT,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            for line in proc.stderr:
                if line.startswith("send: 3/9"):
                    break
            proc.send_signal(signal.SIGINT)
            rest = proc.stderr.read()
            assert proc.wait(timeout=30) == 130
        finally:
            proc.kill()
            proc.stderr.close()
        steps = sent(server, b"STEP")
        done = int(rest.split("stopped after ")[1].split(" ")[0])
        assert 3 <= done < 9 and len(steps) == done  # the one under way finished, no more
        assert "nothing further was sent" in rest
        time.sleep(0.3)
        assert len(sent(server, b"STEP")) == done
        assert server.arm.counters == targets[done - 1]


# --- recover -----------------------------------------------------------------------------------


def crashed_session(path, state, *edits):
    """Edits journaled as a session makes them, then abandoned (as a crash leaves them)."""
    editor = ProgramEditor.open(path, PROFILE)
    journal = Journal(path, state_folder=state)
    journal.attach(editor)
    for wp in edits:
        editor.add(wp)
    journal.close()
    return editor.program


def test_recover_lists_restores_and_discards(tmp_path):
    env = {"XDG_STATE_HOME": str(tmp_path / "xdg")}
    state = tmp_path / "xdg" / "tm-tui" / "journal"
    path = write(tmp_path, Waypoint((0, 20, -40, 20, 0), 10))
    on_disk = path.read_text()
    assert tm("recover", env=env).stdout.strip() == "nothing to recover"
    wanted = crashed_session(path, state, Waypoint((10, 20, -40, 20, 0), 10, None, "lost?"))
    listing = tm("recover", env=env).stdout
    assert listing.startswith("1. 1 unsaved edit to p.toml") and str(path) in listing
    other = tmp_path / "copy.toml"
    tm("recover", path, "--restore", "1", "--to", other, env=env)
    assert load_program(other, PROFILE) == wanted and path.read_text() == on_disk
    assert "nothing to recover" in tm("recover", path, env=env).stdout

    crashed_session(path, state, Waypoint((20, 20, -40, 20, 0), 10))
    tm("recover", path, "--restore", "1", env=env)
    assert load_program(path, PROFILE).waypoints[-1].q_deg[0] == 20

    crashed_session(path, state, Waypoint((30, 20, -40, 20, 0), 10))
    assert "discarded" in tm("recover", "--discard", "1", env=env).stdout
    assert "nothing to recover" in tm("recover", env=env).stdout
    assert load_program(path, PROFILE).waypoints[-1].q_deg[0] == 20


def test_recover_never_overwrites_a_file_changed_since(tmp_path):
    env = {"XDG_STATE_HOME": str(tmp_path / "xdg")}
    state = tmp_path / "xdg" / "tm-tui" / "journal"
    path = write(tmp_path, Waypoint((0, 20, -40, 20, 0), 10))
    crashed_session(path, state, Waypoint((10, 20, -40, 20, 0), 10))
    write(tmp_path, Waypoint((5, 20, -40, 20, 0), 10))  # someone saved another version
    changed = path.read_text()
    proc = tm("recover", path, "--restore", "1", env=env, ok=(1,))
    assert "changed on disk" in proc.stderr and path.read_text() == changed
    assert tm("recover", path, "--restore", "2", env=env, ok=(2,)).stderr
