"""Joints and grip to motor half-steps: the cable coupling, rounding once, no drift."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.arm import default_profile
from tm_tui.core.errors import JointLimitError, StepRangeError
from tm_tui.core.steps import (
    joints_from_steps,
    relative_steps,
    steps_float_batch,
    steps_from_joints,
)

P = default_profile()


def test_hand_worked_example_with_cable_coupling():
    # trunk 10, shoulder 20, elbow -30, pitch 5, roll 15 deg, grip 1 inch
    s = steps_from_joints(P, (10, 20, -30, 5, 15), 25.4)
    assert s == (
        round(19.64 * 10),  # 196
        round(-19.64 * 20),  # -393
        round(-11.55 * (20 - 30)),  # 116 (115.5)
        round(-4.27 * (20 - 30 + 5 + 15)),  # -43 (-42.7)
        round(-4.27 * (20 - 30 + 5 - 15)),  # 85 (85.4)
        round(-11.55 * (20 - 30) + 371),  # 487 (486.5)
    )


def test_home_is_all_zero_and_shoulder_moves_elbow_motor():
    assert steps_from_joints(P, (0, 0, 0, 0, 0), 0) == (0,) * 6
    s = steps_from_joints(P, (0, 30, 0, 0, 0), 0)
    assert s[2] != 0 and s[5] == s[2]  # elbow and gripper motors follow the upper arm


in_range = st.tuples(*(st.floats(j.min_deg, j.max_deg) for j in P.joints))


@given(in_range, st.floats(0, 76.2))
def test_counters_back_to_joints_within_half_a_step(q, g):
    back_q, back_g = joints_from_steps(P, steps_from_joints(P, q, g))
    # one half-step of error per motor, spread through the coupling
    tol = [0.5 / 19.64, 0.5 / 19.64, 1 / 11.55 + 0.5 / 19.64, 3 / 4.27, 1 / 4.27]
    for a, b, t in zip(back_q, q, tol, strict=True):
        assert abs(a - b) <= t + 1e-9
    assert abs(back_g - g) <= 1.0 / (371 / 25.4) + 1e-9


@given(in_range, st.floats(0, 76.2))
def test_unrounded_round_trip_is_exact(q, g):
    Q, G = joints_from_steps(P, steps_float_batch(P, np.array([q]), np.array([g]))[0])
    np.testing.assert_allclose(Q, q, atol=1e-9)
    assert G == pytest.approx(g, abs=1e-9)


def test_a_long_sequence_never_drifts():
    rng = np.random.default_rng(3)
    counters = (0,) * 6
    targets = []
    for _ in range(20):
        q = [rng.uniform(j.min_deg, j.max_deg) * 0.5 for j in P.joints]
        targets.append(steps_from_joints(P, q, rng.uniform(0, 70)))
        rel = relative_steps(targets[-1], counters)
        counters = tuple(c + r for c, r in zip(counters, rel, strict=True))
    assert counters == targets[-1]


def test_out_of_range_values_name_the_joint():
    with pytest.raises(JointLimitError, match="shoulder would be 150.00 deg"):
        steps_from_joints(P, (0, 150, 0, 0, 0), 0)
    with pytest.raises(JointLimitError, match="grip"):
        steps_from_joints(P, (0, 0, 0, 0, 0), 80)
    assert steps_from_joints(P, (90, 144, -149, 90, 360), 76.2)  # every limit exactly


def test_counts_beyond_16_bits_are_refused():
    with pytest.raises(StepRangeError, match="trunk motor would need"):
        steps_from_joints(P, (2000, 0, 0, 0, 0), 0, check=False)


def test_a_joint_just_past_its_limit_is_refused():
    lo, hi = P.joints[1].min_deg, P.joints[1].max_deg
    assert steps_from_joints(P, (0, hi, -140, 0, 0), 0)  # on the limit: fine
    for past in (hi + 0.01, hi + 0.5):
        with pytest.raises(JointLimitError, match="shoulder"):
            steps_from_joints(P, (0, past, -140, 0, 0), 0)
    with pytest.raises(JointLimitError, match="shoulder"):
        steps_from_joints(P, (0, lo - 0.5, 0, 0, 0), 0)
