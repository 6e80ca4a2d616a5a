"""Arm profiles: the built-in defaults and clear errors for bad files."""

from pathlib import Path

import pytest

from tm_tui.core.arm import default_profile, load_profile
from tm_tui.core.errors import ProfileError

PROFILES = Path(__file__).parents[2] / "programs" / "profiles"


def test_builtin_profile_has_the_teachmover_facts():
    p = default_profile()
    assert p.geometry.base_height_mm == 195.0 and p.geometry.upper_arm_mm == 177.8
    assert p.joint("elbow").steps_per_deg == 11.55 and p.joint("shoulder").max_deg == 144
    assert p.grip.steps_per_inch == 371 and p.grip.max_mm == pytest.approx(76.2)
    assert p.serial.baud == 9600 and p.serial.command_symbol == "@"
    assert p.program_steps == 53 and p.speed.max == 240
    assert p.speed.half_steps_per_second(240) == pytest.approx(500, rel=1e-3)


def test_example_profile_equals_the_builtin():
    assert load_profile(PROFILES / "teachmover.toml") == default_profile()


def write(tmp_path, text):
    f = tmp_path / "arm.toml"
    f.write_text(text)
    return f


def base_text():
    return (PROFILES / "teachmover.toml").read_text()


@pytest.mark.parametrize(
    ("old", "new", "key", "why"),
    [
        ("max_deg = 144.0", 'max_deg = "lots"', "joints.shoulder.max_deg", "expected a number"),
        ("min_deg = -149.0", "min_deg = 10.0", "joints.elbow.min_deg", "below max_deg"),
        ("program_steps = 53", "program_steps = 0", "memory.program_steps", "at least 1"),
        ("program_steps = 53", "program_steps = true", "memory.program_steps", "got True"),
        ('command_symbol = "@"', 'command_symbol = "@@"', "serial.command_symbol", "single"),
        ("version = 1", "version = 9", "version", "newer"),
        ("tick_us = 133.333", "tick_ms = 1", "speed.tick_ms", "unknown key"),
    ],
)
def test_bad_values_name_file_line_and_key(tmp_path, old, new, key, why):
    text = base_text()
    assert old in text
    f = write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(ProfileError) as info:
        load_profile(f)
    err = info.value
    assert err.key == key and why in str(err) and str(f) in str(err)
    line = text.replace(old, new, 1).splitlines()[err.line - 1]
    assert key.split(".")[-1] in line


def test_syntax_error_gives_the_line(tmp_path):
    f = write(tmp_path, 'format = "tm-tui-arm-profile"\nversion = 1\nname = \n')
    with pytest.raises(ProfileError) as info:
        load_profile(f)
    assert info.value.line == 3 and "not valid TOML" in str(info.value)


def test_missing_joint_and_missing_file(tmp_path):
    text = base_text()
    start = text.index("[joints.roll]")
    f = write(tmp_path, text[:start] + text[text.index("[grip]") :])
    with pytest.raises(ProfileError, match="joints.roll"):
        load_profile(f)
    with pytest.raises(ProfileError, match="no such file"):
        load_profile(tmp_path / "nope.toml")


# --- hostile numbers: every one must be finite and physically sensible ------------------------


@pytest.mark.parametrize(
    ("old", "new", "key", "why"),
    [
        # NaN and infinities in every kind of number the profile holds
        ("table_z_mm = 0.0 ", "table_z_mm = -inf ", "collision.table_z_mm", "finite"),
        ("table_z_mm = 0.0 ", "table_z_mm = nan ", "collision.table_z_mm", "finite"),
        ("max_deg = 144.0", "max_deg = inf", "joints.shoulder.max_deg", "finite"),
        ("min_deg = -35.0", "min_deg = -inf", "joints.shoulder.min_deg", "finite"),
        ("min_deg = -35.0", "min_deg = nan", "joints.shoulder.min_deg", "finite"),
        ("steps_per_deg = 11.55", "steps_per_deg = inf", "joints.elbow.steps_per_deg", "finite"),
        ("steps_per_deg = 11.55", "steps_per_deg = nan", "joints.elbow.steps_per_deg", "finite"),
        ("upper_arm_mm = 177.8", "upper_arm_mm = inf", "geometry.upper_arm_mm", "finite"),
        ("forearm_mm = 177.8", "forearm_mm = nan", "geometry.forearm_mm", "finite"),
        ("max_mm = 76.2", "max_mm = inf", "grip.max_mm", "finite"),
        ("steps_per_inch = 371.0", "steps_per_inch = nan", "grip.steps_per_inch", "finite"),
        ("tick_us = 133.333", "tick_us = nan", "speed.tick_us", "finite"),
        ("tick_us = 133.333", "tick_us = inf", "speed.tick_us", "finite"),
        ("table_margin_mm = 5.0", "table_margin_mm = nan", "collision.table_margin_mm", "finite"),
        ("path_step_mm = 3.0", "path_step_mm = nan", "collision.path_step_mm", "finite"),
        ("base_top_mm = 177.8", "base_top_mm = inf", "collision.base_top_mm", "finite"),
        # finite, but no arm is like that
        ("path_step_mm = 3.0", "path_step_mm = 1e-300", "collision.path_step_mm", "0.1"),
        ("path_step_mm = 3.0", "path_step_mm = 51.0", "collision.path_step_mm", "at most 50"),
        ("upper_arm_mm = 177.8", "upper_arm_mm = 1e308", "geometry.upper_arm_mm", "less than"),
        ("upper_arm_mm = 177.8", "upper_arm_mm = 1e-300", "geometry.upper_arm_mm", "at least"),
        ("table_z_mm = 0.0 ", "table_z_mm = -1e12 ", "collision.table_z_mm", "at least"),
        ("max_deg = 144.0", "max_deg = 1e300", "joints.shoulder.max_deg", "at most 720"),
        ("min_deg = -35.0", "min_deg = 144.0", "joints.shoulder.min_deg", "below max_deg"),
        ("steps_per_deg = 11.55", "steps_per_deg = -11.55", "joints.elbow.steps_per_deg", "at"),
        ("steps_per_deg = 11.55", "steps_per_deg = 1e-300", "joints.elbow.steps_per_deg", "at"),
        ("min_mm = 0.0", "min_mm = 76.2", "grip.min_mm", "not valid"),
        ("tick_us = 133.333", "tick_us = 0.0", "speed.tick_us", "at least 1"),
        ("tick_us = 133.333", "tick_us = 1e300", "speed.tick_us", "at most"),
        ("table_margin_mm = 5.0", "table_margin_mm = -1.0", "collision.table_margin_mm", "at"),
        ("finger_radius_mm = 6.0", "finger_radius_mm = 0.0", "collision.finger_radius_mm", "zero"),
        ("program_steps = 53", "program_steps = 256", "memory.program_steps", "at most 255"),
        ("program_steps = 53", "program_steps = -1", "memory.program_steps", "at least 1"),
        ("baud = 9600", "baud = 0", "serial.baud", "at least 50"),
        ("baud = 9600", "baud = -9600", "serial.baud", "at least 50"),
        ("baud = 9600", "baud = 99999999999999999999", "serial.baud", "at most 4000000"),
        ("baud = 9600", "baud = 1" + "0" * 400, "serial.baud", "at most 4000000"),
        ("upper_arm_mm = 177.8", "upper_arm_mm = 1" + "0" * 400, "geometry.upper_arm_mm", "size"),
        ("min = 0", "min = -1" + "0" * 400, "speed.max", "within 0..254"),
        ('command_symbol = "@"', 'command_symbol = "5"', "serial.command_symbol", "digit"),
        ('command_symbol = "@"', 'command_symbol = ","', "serial.command_symbol", "comma"),
        ('command_symbol = "@"', 'command_symbol = " "', "serial.command_symbol", "space"),
        ('command_symbol = "@"', 'command_symbol = "\\r"', "serial.command_symbol", "single"),
        ('command_symbol = "@"', 'command_symbol = "é"', "serial.command_symbol", "printable"),
        # wrong types: text, and booleans (a bool is an int in Python)
        ("tick_us = 133.333", 'tick_us = "fast"', "speed.tick_us", "expected a number"),
        ("upper_arm_mm = 177.8", "upper_arm_mm = true", "geometry.upper_arm_mm", "expected"),
        ("baud = 9600", "baud = true", "serial.baud", "expected a whole number"),
        ("baud = 9600", "baud = 9600.0", "serial.baud", "expected a whole number"),
        ("program_steps = 53", "program_steps = false", "memory.program_steps", "expected"),
        ("steps_per_deg = 11.55", "steps_per_deg = [11.55]", "joints.elbow.steps_per_deg", "a"),
        ('command_symbol = "@"', "command_symbol = 64", "serial.command_symbol", "text"),
        ("program_steps = 53", "program_steps = 53\nslots = 2", "memory.slots", "unknown key"),
        ("steps_per_deg = 11.55", "steps_per_deg = 11.55\nmax = 3", "joints.elbow.max", "unknown"),
    ],
)
def test_hostile_numbers_are_refused_naming_file_line_and_key(tmp_path, old, new, key, why):
    text = base_text()
    assert old in text
    bad = text.replace(old, new, 1)
    f = write(tmp_path, bad)
    with pytest.raises(ProfileError) as info:
        load_profile(f)
    err = info.value
    assert err.key == key, str(err)
    assert why in err.why and str(f) in str(err) and len(str(err)) < 300
    assert key.split(".")[-1] in bad.splitlines()[err.line - 1]


def test_a_fine_path_step_over_a_huge_arm_is_refused_not_checked_for_ever(tmp_path):
    # each number alone is allowed; together the longest move would take millions of samples
    text = base_text()
    for old, new in [
        ("upper_arm_mm = 177.8", "upper_arm_mm = 9000.0"),
        ("forearm_mm = 177.8", "forearm_mm = 9000.0"),
        ("path_step_mm = 3.0", "path_step_mm = 0.1"),
    ]:
        text = text.replace(old, new, 1)
    with pytest.raises(ProfileError) as info:
        load_profile(write(tmp_path, text))
    assert info.value.key == "collision.path_step_mm" and "samples" in info.value.why


def test_the_sample_bound_is_what_the_path_check_really_takes():
    from tm_tui.core.arm import most_move_samples
    from tm_tui.core.safety import check_segment

    p = default_profile()
    low = [j.min_deg for j in p.joints]
    high = [j.max_deg for j in p.joints]
    result = check_segment(p, low, p.grip.min_mm, high, p.grip.max_mm)
    assert result.samples == most_move_samples(p) > 100


def test_the_finest_allowed_path_step_still_loads_for_the_teachmover(tmp_path):
    text = base_text().replace("path_step_mm = 3.0", "path_step_mm = 0.1", 1)
    assert load_profile(write(tmp_path, text)).collision.path_step_mm == 0.1
