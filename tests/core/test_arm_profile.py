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
