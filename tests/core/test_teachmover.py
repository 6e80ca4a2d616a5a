"""TeachMover kinematics: hand-checked poses, IK branches and every failure reason."""

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from tm_tui.core.errors import UnreachableError
from tm_tui.core.teachmover import TeachMover, teachmover_chain

ARM = TeachMover()
H, L1, L2 = 195.0, 177.8, 96.5
deg = math.radians


def test_home_is_stretched_out_in_front():
    T = ARM.chain.fkine([0] * 5)
    np.testing.assert_allclose(T[:3, 3], [452.1, 0, 195], atol=1e-9)
    np.testing.assert_allclose(T[:3, 2], [1, 0, 0], atol=1e-12)  # approach points forward


def test_elbow_bent_90_points_forearm_down():
    q = [0, 0, deg(-90), 0, 0]
    np.testing.assert_allclose(ARM.chain.fkine(q)[:3, 3], [L1, 0, H - L1 - L2], atol=1e-9)


def test_trunk_90_turns_the_arm_to_y():
    np.testing.assert_allclose(
        ARM.chain.fkine([deg(90), 0, 0, 0, 0])[:3, 3], [0, 452.1, 195], atol=1e-9
    )


def test_shoulder_up_90_points_straight_up():
    np.testing.assert_allclose(ARM.tip([0, deg(90), 0, 0, 0]), [0, 0, H + 2 * L1 + L2], atol=1e-9)


def test_closed_form_matches_the_dh_product():
    rng = np.random.default_rng(7)
    for q in rng.uniform(-3, 3, (200, 5)):
        np.testing.assert_allclose(ARM.fkine(q), ARM.chain.fkine(q), atol=1e-9)


def test_pose_pitch_is_sum_of_joint_angles():
    p = ARM.pose([0.2, deg(30), deg(-50), deg(-25), deg(40)])
    assert math.degrees(p.pitch) == pytest.approx(-45)
    assert math.degrees(p.roll) == pytest.approx(40)


joint_sets = st.tuples(*(st.floats(lo, hi) for lo, hi in ARM.limits))


@given(joint_sets)
def test_ik_of_fk_returns_the_target_and_the_configuration(q):
    p = ARM.pose(q)
    assume(p.z >= 0)
    sols = ARM.ik(p.x, p.y, p.z, p.pitch, p.roll, current=q)
    np.testing.assert_allclose(sols[0].q, q, atol=1e-6)
    for s in sols:
        assert ARM.in_limits(s.q)
        back = ARM.pose(s.q)
        np.testing.assert_allclose(back.xyz, p.xyz, atol=1e-9)
        assert math.remainder(back.pitch - p.pitch, 2 * math.pi) == pytest.approx(0, abs=1e-9)
        assert back.roll == pytest.approx(p.roll)


def test_report_ik_formulas_elbow_up():
    x, y, z, P = 250.0, 120.0, 100.0, deg(-30)
    sol = ARM.ik(x, y, z, P, 0.0)[0]
    r = math.hypot(x, y)
    r0, z0 = r - L2 * math.cos(P), z - L2 * math.sin(P) - H
    beta, alpha = math.atan2(z0, r0), math.acos(math.hypot(r0, z0) / (2 * L1))
    expected = [math.atan2(y, x), alpha + beta, -2 * alpha, P + alpha - beta, 0.0]
    assert sol.branch == "elbow up"
    np.testing.assert_allclose(sol.q, expected, atol=1e-12)


def wide_elbow_arm():
    import dataclasses

    from tm_tui.core.arm import default_profile

    prof = default_profile()
    joints = list(prof.joints)
    joints[2] = dataclasses.replace(joints[2], min_deg=-150, max_deg=150)
    joints[3] = dataclasses.replace(joints[3], min_deg=-180, max_deg=180)
    return TeachMover(dataclasses.replace(prof, joints=tuple(joints)))


def test_elbow_down_is_returned_when_the_limits_allow_it():
    arm = wide_elbow_arm()
    sols = arm.ik(300, 0, 300, deg(-45), 0)
    branches = [s.branch for s in sols]
    assert branches[0] == "elbow up" and "elbow down" in branches
    down = next(s for s in sols if s.branch == "elbow down")
    assert down.q[2] > 0
    np.testing.assert_allclose(arm.tip(down.q), [300, 0, 300], atol=1e-9)


def test_best_first_is_closest_to_current():
    arm = wide_elbow_arm()
    target = (300.0, 0.0, 300.0, deg(-45), 0.0)
    sols = arm.ik(*target)
    assert len(sols) >= 2
    for s in sols:
        assert arm.ik(*target, current=s.q)[0] == s


def test_default_limits_exclude_elbow_down():
    assert [s.branch for s in ARM.ik(300, 0, 150, deg(-45), 0)] == ["elbow up"]


BEHIND = (deg(20), deg(125), deg(-40), deg(10), 0.0)  # tip behind the trunk axis


def test_target_behind_the_base_reaches_over_the_shoulder():
    x, y, z = ARM.tip(BEHIND)
    assert x < 0  # behind, where facing the target would need trunk 200 deg
    sols = ARM.ik(x, y, z, ARM.pose(BEHIND).pitch, 0)
    assert sols and all("over the shoulder" in s.branch for s in sols)
    np.testing.assert_allclose(sols[0].q, BEHIND, atol=1e-9)


@pytest.mark.parametrize(
    ("target", "reason", "words"),
    [
        ((600, 0, 150, deg(-45), 0), "too_far", "too far"),
        ((96.5, 0, 195, 0, 0), "too_close", "too close"),
        ((300, 0, -10, deg(-45), 0), "below_table", "below the table"),
        ((200, 0, 300, deg(120), 0), "joint_limit", "pitch"),
        ((300, 0, 150, 0, deg(400)), "joint_limit", "roll"),
    ],
)
def test_every_failure_reason(target, reason, words):
    with pytest.raises(UnreachableError) as info:
        ARM.ik(*target)
    assert info.value.reason == reason
    assert words in str(info.value)


def test_joint_limit_message_gives_value_and_range():
    with pytest.raises(UnreachableError, match=r"joint 5 \(roll\) would be 400.0 deg.*-360..360"):
        ARM.ik(300, 0, 150, 0, deg(400))


def test_reach_envelope_is_a_closed_outline_containing_home():
    env = ARM.reach_envelope
    assert env.shape[1] == 2 and np.allclose(env[0], env[-1])
    assert env[:, 0].max() == pytest.approx(452.1, abs=3)
    assert env[:, 0].min() < 0  # reaches behind over the shoulder


def test_chain_carries_the_profile_limits():
    chain = teachmover_chain()
    assert [lk.name for lk in chain.links] == ["trunk", "shoulder", "elbow", "pitch", "roll"]
    assert math.degrees(chain.links[2].qlim[0]) == pytest.approx(-149)
    assert not chain.within_limits([0, deg(150), 0, 0, 0])
