"""Waypoint programs: the model, the file format, its errors, and the CSV export."""

import csv
import io
import math
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.arm import default_profile
from tm_tui.core.errors import ProgramFileError
from tm_tui.core.program import (
    CSV_COLUMNS,
    JOINT_KEYS,
    Program,
    ProgramEditError,
    Waypoint,
    WaypointError,
    dumps_program,
    load_program,
    loads_program,
    loop_check,
    pose_of,
    program_csv,
    safety_report,
    save_program,
    validate_program,
    waypoint_statuses,
)
from tm_tui.core.teachmover import TeachMover

PROFILE = default_profile()
ARM = TeachMover(PROFILE)
EXAMPLES = sorted((Path(__file__).parents[2] / "programs" / "waypoints").glob("*.toml"))


def small_program():
    return Program(
        "demo",
        PROFILE.name,
        190,
        (
            Waypoint.home(),
            Waypoint((10, 20, -30, 5, 0), 12.5, 140, "first"),
            Waypoint((-20, 40, -80, -30, 90), 30.0, None, ""),
        ),
    )


# --- the model ---------------------------------------------------------------------------------


def test_new_program_is_just_home_at_the_default_speed():
    prog = Program.new(PROFILE, "mine")
    assert len(prog) == 1 and prog.waypoints[0].is_home
    assert prog.default_speed == PROFILE.speed.default and prog.profile == PROFILE.name


def test_waypoint_values_are_kept_to_a_fixed_precision_so_files_say_exactly_what_memory_holds():
    wp = Waypoint((1.234567891, -0.0, 0, 0, 0), 3.33333333)
    assert wp.q_deg == (1.2346, 0.0, 0.0, 0.0, 0.0) and wp.grip_mm == 3.3333
    assert math.copysign(1, wp.q_deg[1]) == 1  # no "-0.0" in a file
    with pytest.raises(ValueError, match="5 joint angles"):
        Waypoint((0, 0, 0), 0)
    with pytest.raises(ValueError, match="whole number"):
        Waypoint((0,) * 5, 0, 12.5)


def test_default_speed_fills_in_for_waypoints_without_one():
    prog = small_program()
    assert prog.speeds == (190, 140, 190)


def test_pose_is_derived_from_the_joints():
    prog = small_program()
    wp = prog.waypoints[1]
    x, y, z, pitch, roll = pose_of(wp, ARM)
    assert (x, y, z) == pytest.approx(ARM.tip([math.radians(v) for v in wp.q_deg]))
    assert pitch == pytest.approx(20 - 30 + 5) and roll == pytest.approx(0)
    assert pose_of(prog.waypoints[0], ARM)[:3] == pytest.approx((452.1, 0, 195))
    # and it is never written down: the file has joints only
    assert "x_mm" not in dumps_program(prog)


def test_check_program_names_the_waypoint_and_what_is_wrong():
    bad = small_program().with_waypoints(
        [Waypoint.home(), Waypoint((0, 150, 0, 0, 0), 0, None, "")]
    )
    with pytest.raises(WaypointError, match=r"waypoint 2: shoulder 150 deg .* -35\.\.144") as e:
        validate_program(PROFILE, bad)
    assert e.value.number == 2 and e.value.key == "shoulder_deg"
    not_home = small_program().with_waypoints([Waypoint((5, 0, 0, 0, 0), 0)])
    with pytest.raises(WaypointError, match="waypoint 1 must be home"):
        validate_program(PROFILE, not_home)
    fast = Program("x", PROFILE.name, 250, (Waypoint.home(),))
    with pytest.raises(ProgramEditError, match="default speed 250 is outside .* 0..240"):
        validate_program(PROFILE, fast)


# --- files -------------------------------------------------------------------------------------


def test_four_examples_ship():
    names = {p.stem for p in EXAMPLES}
    assert {"pick_and_place", "stack_three_blocks", "square_in_the_air", "wrist_demo"} <= names


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_round_trip_is_byte_identical(path, tmp_path):
    text = path.read_text(encoding="utf-8")
    prog = load_program(path, PROFILE)
    assert dumps_program(prog) == text
    out = tmp_path / path.name
    save_program(prog, out, PROFILE)
    assert out.read_bytes() == path.read_bytes()
    assert load_program(out, PROFILE) == prog


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_passes_every_safety_check(path):
    prog = load_program(path, PROFILE)
    report = safety_report(PROFILE, prog)
    assert report.ok, report.lines()
    assert loop_check(PROFILE, prog).ok
    assert waypoint_statuses(report) == ["ok"] * len(prog)
    # physically plausible: the tip stays above the table and within the arm's reach
    for wp in prog.waypoints:
        x, y, z, _, _ = pose_of(wp, ARM)
        assert z >= 10 and math.hypot(x, y) <= 455


def test_statuses_say_what_is_wrong_with_a_waypoint_and_the_move_into_it():
    prog = small_program().with_waypoints(
        [Waypoint.home(), Waypoint((0, -35, 0, -55, 0), 0, None, "in the table")]
    )
    status = waypoint_statuses(safety_report(PROFILE, prog))
    assert status[0] == "ok"
    assert status[1].startswith("move here: collision:") and "; collision:" in status[1]


def test_the_core_program_modules_import_nothing_heavy():
    import subprocess
    import sys

    code = (
        "import sys; import tm_tui.core.program, tm_tui.core.journal, tm_tui.core.plan; "
        "print(' '.join(sorted(sys.modules)))"
    )
    mods = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    heavy = {"textual", "serial", "rich", "plotext", "tomli_w"}
    assert not {m.split(".")[0] for m in mods.stdout.split()} & heavy


@st.composite
def programs(draw):
    def joint(spec):
        return st.floats(spec.min_deg, spec.max_deg, allow_nan=False)

    text = st.text(
        st.characters(blacklist_categories=("Cc", "Cs")), max_size=30
    )  # quotes, backslashes, unicode: all must survive
    rows = [Waypoint.home(draw(st.none() | st.integers(0, 240)), draw(text))]
    for _ in range(draw(st.integers(0, 6))):
        q = tuple(draw(joint(s)) for s in PROFILE.joints)
        rows.append(
            Waypoint(
                q,
                draw(st.floats(0, PROFILE.grip.max_mm)),
                draw(st.none() | st.integers(0, 240)),
                draw(text),
            )
        )
    return Program(draw(text), draw(text), draw(st.integers(0, 240)), tuple(rows), draw(text))


@given(programs())
def test_any_valid_program_survives_a_save_and_load(prog):
    text = dumps_program(prog)
    back = loads_program(text, PROFILE)
    assert back == prog
    assert dumps_program(back) == text


GOOD = dumps_program(small_program())


def mutate(old, new, count=1):
    assert GOOD.count(old) >= count, old
    return GOOD.replace(old, new, count)


def nth_line(text, needle, n=1):
    hits = [i for i, line in enumerate(text.splitlines(), start=1) if line.startswith(needle)]
    return hits[n - 1]


def drop_nth(text, needle, n):
    lines = text.splitlines(keepends=True)
    hits = [i for i, line in enumerate(lines) if line.startswith(needle)]
    del lines[hits[n - 1]]
    return "".join(lines)


BAD = [
    # (id, text, key, line finder, message fragment)
    (
        "syntax",
        mutate("default_speed = 190", "default_speed = = 190"),
        None,
        "default_speed",
        "not valid TOML",
    ),
    (
        "wrong type",
        mutate("shoulder_deg = 20.0", 'shoulder_deg = "twenty"'),
        "waypoint.2.shoulder_deg",
        'shoulder_deg = "twenty"',
        "expected a number",
    ),
    (
        "float speed",
        mutate("speed = 140", "speed = 140.0"),
        "waypoint.2.speed",
        "speed = 140.0",
        "whole number",
    ),
    (
        "out of range",
        mutate("elbow_deg = -80.0", "elbow_deg = 10.0"),
        "waypoint.3.elbow_deg",
        "elbow_deg = 10.0",
        "elbow 10 deg is outside its range -149..0",
    ),
    (
        "grip range",
        mutate("grip_mm = 30.0", "grip_mm = 90.0"),
        "waypoint.3.grip_mm",
        "grip_mm = 90.0",
        "grip opening 90 mm",
    ),
    (
        "speed range",
        mutate("speed = 140", "speed = 300"),
        "waypoint.2.speed",
        "speed = 300",
        "speed 300 is outside",
    ),
    (
        "nan",
        mutate("pitch_deg = 5.0", "pitch_deg = nan"),
        "waypoint.2.pitch_deg",
        "pitch_deg = nan",
        "finite",
    ),
    (
        "newer version",
        mutate("version = 1", "version = 2"),
        "version",
        "version = 2",
        "newer than this tm-tui",
    ),
    (
        "wrong format",
        mutate('format = "tm-tui-program"', 'format = "tm-tui-dh"'),
        "format",
        'format = "tm-tui-dh"',
        "expected format",
    ),
    (
        "unknown key",
        mutate("grip_mm = 12.5", "grip_mm = 12.5\nx_mm = 300.0"),
        "waypoint.2.x_mm",
        "x_mm",
        "computed from the joints",
    ),
    (
        "unknown top key",
        mutate("version = 1", "version = 1\nauthor = 'me'"),
        "author",
        "author",
        "unknown key",
    ),
    (
        "not home",
        mutate("trunk_deg = 0.0", "trunk_deg = 3.0"),
        "waypoint.1.trunk_deg",
        "trunk_deg = 3.0",
        "waypoint 1 must be home",
    ),
    (
        "default speed",
        mutate("default_speed = 190", "default_speed = 241"),
        "default_speed",
        "default_speed = 241",
        "default speed 241",
    ),
]


@pytest.mark.parametrize("case", BAD, ids=[c[0] for c in BAD])
def test_a_bad_file_names_the_file_line_and_key(case, tmp_path):
    _, text, key, finder, fragment = case
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProgramFileError) as e:
        load_program(path, PROFILE)
    err = e.value
    assert err.path == str(path) and fragment in str(err)
    assert err.key == key
    assert err.line == nth_line(text, finder)
    assert str(path) in str(err) and f"line {err.line}" in str(err)
    assert path.read_text(encoding="utf-8") == text  # reading never touches the file


def test_a_missing_key_points_at_its_waypoint():
    text = drop_nth(GOOD, "elbow_deg", 3)
    with pytest.raises(ProgramFileError) as e:
        loads_program(text, PROFILE, "p.toml")
    assert e.value.key == "waypoint.3.elbow_deg" and "missing" in str(e.value)
    assert e.value.line == nth_line(text, "[[waypoint]]", 3)


def test_no_waypoints_and_missing_files_are_explained(tmp_path):
    head = GOOD.split("[[waypoint]]")[0]
    with pytest.raises(ProgramFileError, match="needs at least one"):
        loads_program(head, PROFILE)
    with pytest.raises(ProgramFileError, match="no such file"):
        load_program(tmp_path / "nope.toml", PROFILE)


def test_optional_keys_default_sensibly(tmp_path):
    text = (
        'format = "tm-tui-program"\nversion = 1\n\n[[waypoint]]\n'
        + "".join(f"{k} = 0\n" for k in JOINT_KEYS)
        + "grip_mm = 0\n"
    )
    path = tmp_path / "hand_written.toml"
    path.write_text(text)
    prog = load_program(path, PROFILE)
    assert prog.name == "hand_written" and prog.profile == PROFILE.name
    assert prog.default_speed == PROFILE.speed.default and prog.waypoints[0].speed is None


def test_saving_an_invalid_program_overwrites_nothing(tmp_path):
    path = tmp_path / "keep.toml"
    save_program(small_program(), path, PROFILE)
    before = path.read_bytes()
    bad = small_program().with_waypoints([Waypoint.home(), Waypoint((0, 0, 5, 0, 0), 0)])
    with pytest.raises(WaypointError):
        save_program(bad, path, PROFILE)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["keep.toml"]  # no temp file left


# --- CSV ---------------------------------------------------------------------------------------


def test_csv_has_the_grid_with_the_derived_pose():
    prog = small_program().with_waypoints(
        [*small_program().waypoints[:2], Waypoint((0, 0, 0, 0, 0), 0, None, 'say "hi", ok')]
    )
    text = program_csv(prog, ARM, ["ok", "ok", "limit: too close"])
    rows = list(csv.DictReader(io.StringIO(text)))
    assert tuple(rows[0]) == CSV_COLUMNS and len(rows) == 3
    second = rows[1]
    assert second["waypoint"] == "2" and float(second["shoulder_deg"]) == 20
    assert second["speed"] == "140" and rows[2]["speed"] == "190"  # default filled in
    x, y, z = ARM.tip([math.radians(v) for v in prog.waypoints[1].q_deg])
    assert float(second["x_mm"]) == pytest.approx(x, abs=1e-3)
    assert float(second["z_mm"]) == pytest.approx(z, abs=1e-3)
    assert float(second["ground_pitch_deg"]) == pytest.approx(-5)
    assert rows[2]["note"] == 'say "hi", ok' and rows[2]["status"] == "limit: too close"


@pytest.mark.parametrize("key", ["trunk_deg", "grip_mm", "speed", "default_speed"])
def test_a_number_with_hundreds_of_digits_is_a_bad_file_not_a_crash(key):
    # TOML integers may be any length; float() of one overflows
    values = {"default_speed": 240, "trunk_deg": 0, "grip_mm": 0, "speed": 240}
    values[key] = int("1" + "0" * 400)
    text = (
        f'format = "tm-tui-program"\nversion = 1\ndefault_speed = {values["default_speed"]}\n'
        f"[[waypoint]]\ntrunk_deg = {values['trunk_deg']}\nshoulder_deg = 0\nelbow_deg = 0\n"
        f"pitch_deg = 0\nroll_deg = 0\ngrip_mm = {values['grip_mm']}\nspeed = {values['speed']}\n"
    )
    with pytest.raises(ProgramFileError) as info:
        loads_program(text, PROFILE, "big.toml")
    where = "" if key == "default_speed" else "waypoint.1."
    assert info.value.key == f"{where}{key}" and len(str(info.value)) < 200
