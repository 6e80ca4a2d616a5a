"""The one-line typed target: what a student may type, and the word named when it is wrong."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.typed_target import TargetSyntaxError, parse_target


@pytest.mark.parametrize(
    "text, cartesian, grip",
    [
        ("x=300 y=0 z=100 pitch=-90", {"x": 300, "y": 0, "z": 100, "pitch": -90}, None),
        ("x=300, z=100", {"x": 300, "z": 100}, None),  # commas between pairs
        ("X: 300mm; Z 100 mm", {"x": 300, "z": 100}, None),  # any case, ':' or a space, units
        ("pitch=-45° roll = -30 deg", {"pitch": -45, "roll": -30}, None),
        ("x = - 30.5 grip 20", {"x": -30.5}, 20),  # a sign typed apart from its number
        ("z=\u2212.5", {"z": -0.5}, None),  # a typographic minus, a leading point
    ],
)
def test_cartesian_lines(text, cartesian, grip):
    typed = parse_target(text)
    assert typed.kind == "cartesian" and typed.cartesian == cartesian and typed.joints == {}
    assert typed.grip_mm == grip


def test_joint_lines_by_number_or_name():
    typed = parse_target("q2=30 q3=-60 grip=25")
    assert typed.kind == "joints" and typed.joints == {1: 30, 2: -60} and typed.grip_mm == 25
    named = parse_target("trunk 10deg, shoulder=20 elbow=-40 q4=5 q5=90")
    assert named.joints == {0: 10, 1: 20, 2: -40, 3: 5, 4: 90}


def test_grip_alone():
    typed = parse_target("grip=12.5mm")
    assert typed.kind == "grip" and typed.grip_mm == 12.5


@pytest.mark.parametrize(
    "text, words",
    [
        ("", ["type a target", "x=300"]),
        ("x=300 wrist=10", ["'wrist'", "x y z pitch roll", "q1..q5"]),
        ("x=300 q2=30", ["x", "q2", "either", "q4 q5"]),  # mixing the two kinds
        ("q2=30 pitch=-90", ["pitch", "q2", "either"]),  # pitch is the hand's, never a joint
        ("x=300,5", ["300,5", "300.5", "point"]),  # a decimal comma is refused, not guessed
        ("x=300 5", ["5", "no name"]),
        ("x=abc", ["x", "'abc'", "number"]),
        ("x=1e5", ["'1e5'"]),
        ("z", ["z needs a value"]),
        ("x=30deg", ["x is in mm, not deg"]),
        ("q2=30mm", ["q2 is in deg, not mm"]),
        ("x=1 y=2 x=3", ["x is given twice"]),
    ],
)
def test_bad_lines_name_the_bad_word(text, words):
    with pytest.raises(TargetSyntaxError) as err:
        parse_target(text)
    for word in words:
        assert word in str(err.value)


@given(st.text(max_size=60))
def test_any_text_is_read_or_refused_with_a_reason_never_a_crash(text):
    try:
        typed = parse_target(text)
    except TargetSyntaxError as exc:
        assert str(exc)
    else:
        assert typed.kind in ("cartesian", "joints", "grip")


@given(
    st.dictionaries(
        st.sampled_from(["x", "y", "z", "pitch", "roll"]),
        st.floats(-1000, 1000, allow_nan=False).map(lambda v: round(v, 3)),
        min_size=1,
    ),
    st.sampled_from([" ", ", ", "; ", ","]),
    st.sampled_from(["=", ":", " ", " = "]),
)
def test_what_is_typed_is_what_is_read(values, between, joiner):
    text = between.join(f"{k}{joiner}{v!r}" for k, v in values.items())
    assert parse_target(text).cartesian == values
