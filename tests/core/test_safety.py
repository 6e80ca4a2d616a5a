"""Safety checks of single poses: each collision kind, near misses, limits at the boundary.

Expected clearances come from hand geometry where a pose makes it simple, and otherwise from a
brute-force oracle written independently of the module: dense points along each part in world
coordinates (from ``TeachMover.fkine``, trunk included), exact point distances.
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from tm_tui.core.arm import default_profile, load_profile
from tm_tui.core.errors import CollisionError, JointLimitError, ProfileError, StepRangeError
from tm_tui.core.safety import (
    PAIRS,
    check_pose,
    check_pose_rad,
    clearances,
    clearances_batch,
    collision_capsules,
)
from tm_tui.core.teachmover import TeachMover

P = default_profile()
C = P.collision
G = P.geometry
ARM = TeachMover(P)
FLOOR = C.table_z_mm + C.table_margin_mm
FINGERS = {"left finger", "right finger"}
PROFILE_TEXT = (Path(__file__).parents[2] / "programs/profiles/teachmover.toml").read_text()


def lab(profile=P, geometry=None, **collision):
    """A lab's tuned profile: the same arm with other collision dimensions."""
    return replace(
        profile,
        collision=replace(profile.collision, **collision),
        geometry=replace(profile.geometry, **(geometry or {})),
    )


def hand_down(r, tip_z, roll_deg=0.0):
    """Joints (deg) putting the tool tip at (r, 0, tip_z) with the hand pointing straight down."""
    return ARM.ik(r, 0.0, tip_z, -math.pi / 2, math.radians(roll_deg))[0].q_deg


# --- the independent oracle --------------------------------------------------------------------


def oracle(profile, q_deg, grip, n=1200):
    """Clearance of every pair by brute force in world coordinates."""
    c, g = profile.collision, profile.geometry
    arm = TeachMover(profile)
    q = np.radians(q_deg)
    _, shoulder, elbow, wrist, _ = arm.joint_points(q)
    T = arm.fkine(q)
    approach, slide = T[:3, 2], T[:3, 1]  # fingers open along the tool's y axis
    roots = g.wrist_to_tip_mm - c.finger_length_mm
    rf = c.finger_radius_mm
    side = (grip / 2 + rf) * slide
    f0 = wrist + (roots + rf) * approach
    f1 = wrist + (g.wrist_to_tip_mm - rf) * approach
    parts = {
        "upper arm": (shoulder, elbow, c.upper_arm_radius_mm),
        "forearm": (elbow, wrist, c.forearm_radius_mm),
        "wrist": (wrist, wrist + roots * approach, c.wrist_radius_mm),
        "right finger": (f0 + side, f1 + side, rf),
        "left finger": (f0 - side, f1 - side, rf),
    }
    t = np.linspace(0, 1, n)[:, None]

    def to_segment(X, a, b):
        d = b - a
        s = np.clip((X - a) @ d / (d @ d), 0, 1)
        return np.linalg.norm(X - (a + s[:, None] * d), axis=1)

    out = {}
    for part, other in PAIRS:
        a, b, r = parts[part]
        X = a + t * (b - a)
        if other == "table":
            out[part, other] = X[:, 2].min() - r - FLOOR
        elif other == "base":
            dr = np.hypot(X[:, 0], X[:, 1]) - c.base_radius_mm
            dz = X[:, 2] - c.base_top_mm
            sdf = np.hypot(np.maximum(dr, 0), np.maximum(dz, 0)) + np.minimum(np.maximum(dr, dz), 0)
            out[part, other] = sdf.min() - r
        else:
            a2, b2, r2 = parts[other]
            out[part, other] = to_segment(X, a2, b2).min() - r - r2
    return out


def oracle_boundary(family, pair, lo, hi, steps=40):
    """The parameter in [lo, hi] where the oracle's clearance of ``pair`` crosses zero."""
    f_lo = oracle(P, *family(lo))[pair]
    assert (f_lo < 0) != (oracle(P, *family(hi))[pair] < 0)
    for _ in range(steps):
        mid = (lo + hi) / 2
        if (oracle(P, *family(mid))[pair] < 0) == (f_lo < 0):
            lo = mid
        else:
            hi = mid
    return (lo + hi) / 2


# --- safe poses ----------------------------------------------------------------------------------


def test_home_is_safe_and_says_how_close_it_comes():
    r = check_pose(P, (0, 0, 0, 0, 0), 0.0)
    assert r and r.kind == "ok" and r.parts is None and r.fraction is None
    # nearest: the finger roots (Lw + rf past the wrist, rf to the side) to the forearm's end
    roots = G.wrist_to_tip_mm - C.finger_length_mm
    expected = math.hypot(roots + C.finger_radius_mm, C.finger_radius_mm)
    expected -= C.finger_radius_mm + C.forearm_radius_mm
    assert r.clearance_mm == pytest.approx(expected, abs=1e-9)
    assert "fingers" in r.message and "forearm" in r.message


def test_links_meeting_at_a_joint_may_overlap_there():
    # at home the upper arm's capsule dips into the base column's top: shoulder and base meet
    assert G.base_height_mm - C.upper_arm_radius_mm < C.base_top_mm
    assert check_pose(P, (0, 0, 0, 0, 0), 0)
    # elbow folded to its limit: forearm and upper arm capsules overlap near the elbow
    folded = (0, 90, -149, 0, 0)
    caps = {c.name: c for c in collision_capsules(P, folded, 0)}
    wrist_to_upper_arm = abs(caps["forearm"].p1[0] - caps["upper arm"].p1[0])
    assert wrist_to_upper_arm < 100  # the forearm lies along the upper arm
    assert check_pose(P, folded, 0).kind == "ok"
    adjacent = {("forearm", "upper arm"), ("wrist", "forearm"), ("upper arm", "base")}
    assert not adjacent & set(PAIRS)


# --- the table -----------------------------------------------------------------------------------


@pytest.mark.parametrize("roll", [0.0, 90.0])
def test_fingers_pointing_down_keep_the_table_margin(roll):
    # pointing straight down, the fingertips are the lowest surface: clearance = tip z - floor
    ok = check_pose(P, hand_down(250, FLOOR + 0.3, roll), 30.0)
    assert ok and ok.clearance_mm == pytest.approx(0.3, abs=1e-6)
    near = check_pose(P, hand_down(250, FLOOR - 0.3, roll), 30.0)
    assert near.kind == "collision" and near.parts[1] == "table" and near.parts[0] in FINGERS
    assert near.depth_mm == pytest.approx(0.3, abs=1e-6)
    assert f"within {FLOOR - 0.3:.1f} mm of the table" in near.message
    # IK refuses a tip below the table, so solve it for an arm standing on a lower table
    deep = TeachMover(lab(table_z_mm=-50.0))
    q = deep.ik(250, 0, -3.0, -math.pi / 2, math.radians(roll))[0].q_deg
    assert check_pose(P, q, 30.0).message.endswith("would go 3.0 mm below the table")


def test_at_roll_0_both_fingers_are_named_together():
    r = check_pose(P, hand_down(250, 1.0), 0.0)
    assert r.message.startswith("the fingers would come within 1.0 mm of the table")


def test_an_open_hand_rolled_90_lowers_one_finger():
    # hand pointing forward, fingers opening up/down: the lower finger hangs grip/2 + rf lower
    q = (0, 3.26, -93.26, 90, 90)  # forearm straight down, hand horizontal
    low_wrist = clearances(P, q, 0.0)["wrist", "table"] + C.wrist_radius_mm  # wrist z - floor
    for grip in (0.0, 76.2):
        d = clearances(P, q, grip)
        lower = min(d["left finger", "table"], d["right finger", "table"])
        assert lower == pytest.approx(low_wrist - grip / 2 - 2 * C.finger_radius_mm, abs=1e-9)
    assert check_pose(P, q, 0.0) and not check_pose(P, q, 76.2)


def test_wrist_below_the_margin_is_a_collision():
    # forearm vertical, hand pointing forward: the wrist (radius 22) hangs lowest
    def pose(gap):
        a = math.degrees(
            math.asin((FLOOR + C.wrist_radius_mm + gap + G.forearm_mm - G.base_height_mm) / 177.8)
        )
        return (0, a, -90 - a, 90, 0)

    assert check_pose(P, pose(0.3), 0).clearance_mm == pytest.approx(0.3, abs=1e-9)
    r = check_pose(P, pose(-0.3), 0)
    assert r.kind == "collision" and r.parts == ("wrist", "table")
    assert r.message == "the wrist would come within 4.7 mm of the table (keep it 5 mm clear)"


def test_forearm_and_upper_arm_below_the_table_in_lab_profiles():
    slim = lab(wrist_radius_mm=10.0)  # a slimmer wrist leaves the forearm lowest
    a = math.degrees(math.asin((FLOOR + C.forearm_radius_mm - 0.3 + 177.8 - 195) / 177.8))
    r = check_pose(slim, (0, a, -90 - a, 90, 0), 0)
    assert r.parts == ("forearm", "table") and r.depth_mm == pytest.approx(0.3, abs=1e-9)
    # a short arm on a thin post, with a thick upper arm: elbow low, forearm reaching back up
    short = lab(
        geometry={"base_height_mm": 120.0},
        base_top_mm=10.0,
        base_radius_mm=5.0,
        upper_arm_radius_mm=30.0,
    )
    r = check_pose(short, (0, -35, -149, 0, 0), 0)
    elbow_z = 120.0 + 177.8 * math.sin(math.radians(-35))
    assert r.parts == ("upper arm", "table")
    assert r.depth_mm == pytest.approx(FLOOR - (elbow_z - 30.0), abs=1e-9)


# --- the base column -----------------------------------------------------------------------------


def test_wrist_beside_the_base_column():
    # hand straight down beside the column: clearance = r - base radius - wrist radius
    side = C.base_radius_mm + C.wrist_radius_mm
    ok = check_pose(P, hand_down(side + 0.3, 60.0), 0)
    assert ok and ok.clearance_mm == pytest.approx(0.3, abs=1e-6)
    r = check_pose(P, hand_down(side - 0.3, 60.0), 0)
    assert r.kind == "collision" and r.parts == ("wrist", "base")
    assert r.message == "the wrist would enter the base column (0.3 mm deep)"


def test_fingers_on_top_of_the_base_column():
    ok = check_pose(P, hand_down(60.0, C.base_top_mm + 0.3), 0)
    assert ok and ok.clearance_mm == pytest.approx(0.3, abs=1e-6)
    r = check_pose(P, hand_down(60.0, C.base_top_mm - 2.0), 0)
    assert r.kind == "collision" and r.parts[0] in FINGERS and r.parts[1] == "base"
    assert r.message == "the fingers would enter the base column (2.0 mm deep)"


def test_forearm_beside_the_base_column():
    def pose(gap):  # forearm hanging straight down at r = base radius + forearm radius + gap
        a = math.degrees(math.acos((C.base_radius_mm + C.forearm_radius_mm + gap) / 177.8))
        return (0, a, -90 - a, 90, 0)

    slim = lab(wrist_radius_mm=10.0)
    assert check_pose(slim, pose(0.3), 0).clearance_mm == pytest.approx(0.3, abs=1e-9)
    r = check_pose(slim, pose(-0.3), 0)
    assert r.parts == ("forearm", "base") and r.depth_mm == pytest.approx(0.3, abs=1e-9)
    # with the TeachMover's own thicker wrist that pose already fails at the wrist
    assert check_pose(P, pose(0.3), 0).parts == ("wrist", "base")


# --- the arm itself ------------------------------------------------------------------------------


def finger_to_upper_arm(grip):
    # elbow folded, hand pitched back, rolled so the fingers open in the arm's plane
    return (0, 140, -141, -90, -90), grip


def test_opening_fingers_hit_the_upper_arm_where_the_oracle_says():
    pair = ("left finger", "upper arm")
    g0 = oracle_boundary(finger_to_upper_arm, pair, 0.0, 76.2)
    assert 20 < g0 < 70
    ok = check_pose(P, *finger_to_upper_arm(g0 - 0.3))
    assert ok and ok.closest == pair and 0 < ok.clearance_mm < 0.3
    r = check_pose(P, *finger_to_upper_arm(g0 + 0.3))
    assert r.kind == "collision" and r.parts == pair
    assert r.message.startswith("the left finger would hit the upper arm (0.")
    assert isinstance(r.error(), CollisionError)
    with pytest.raises(CollisionError, match="left finger would hit the upper arm"):
        r.raise_if_unsafe()


def test_every_pair_agrees_with_the_oracle():
    rng = np.random.default_rng(11)
    lo, hi = np.array(P.limits_deg).T
    seen_finger_base = 0
    for _ in range(150):
        q = rng.uniform(lo, hi)
        grip = rng.uniform(0, 76.2)
        mine = clearances(P, q, grip)
        ref = oracle(P, q, grip)
        for pair in PAIRS:
            if pair[1] == "base" and pair[0] in FINGERS:
                # square-edged rim for the fingers: never misses, at most rf*(sqrt2-1) too careful
                if ref[pair] < -0.1:
                    assert mine[pair] < 0, (q, grip, pair)
                if mine[pair] < 0:
                    seen_finger_base += 1
                    assert ref[pair] < C.finger_radius_mm * (math.sqrt(2) - 1) + 0.1
                continue
            # the oracle's dense sampling overestimates a minimum by up to half its spacing
            assert ref[pair] - 0.1 <= mine[pair] <= ref[pair] + 1e-6, (q, grip, pair)
    assert seen_finger_base > 5


def test_one_pose_and_many_at_once_give_the_same_clearances():
    rng = np.random.default_rng(3)
    lo, hi = np.array(P.limits_deg).T
    Q = rng.uniform(lo, hi, (300, 5))
    grips = rng.uniform(0, 76.2, 300)
    D = clearances_batch(P, Q, grips)
    for k in range(0, 300, 7):
        one = clearances(P, Q[k], grips[k])
        np.testing.assert_allclose([one[p] for p in PAIRS], D[:, k], atol=1e-9)
        a = check_pose(P, Q[k], grips[k])
        b = check_pose_rad(P, np.radians(Q[k]), grips[k])
        assert (a.kind, a.parts) == (b.kind, b.parts)
        assert a.clearance_mm == pytest.approx(b.clearance_mm, abs=1e-9)


# --- joint ranges --------------------------------------------------------------------------------

HOME = (0, 0, 0, 0, 0)
BOUNDARIES = [  # (joint, index, limit, a safe pose with that joint on it)
    ("trunk", 0, -90, (-90, 0, 0, 0, 0)),
    ("trunk", 0, 90, (90, 0, 0, 0, 0)),
    ("shoulder", 1, 144, (0, 144, -90, 0, 0)),
    ("elbow", 2, -149, (0, 90, -149, 0, 0)),
    ("elbow", 2, 0, HOME),
    ("pitch", 3, -90, (0, 30, -30, -90, 0)),
    ("pitch", 3, 90, (0, 30, -30, 90, 0)),
    ("roll", 4, -360, (0, 0, 0, 0, -360)),
    ("roll", 4, 360, (0, 0, 0, 0, 360)),
]


@pytest.mark.parametrize(("name", "i", "edge", "pose"), BOUNDARIES)
def test_limits_hold_exactly_at_the_boundary(name, i, edge, pose):
    lo, hi = P.limits_deg[i]
    assert pose[i] == edge and edge in (lo, hi)
    at = check_pose(P, pose, 0.0)
    assert at.kind == "ok", at.message
    assert check_pose_rad(P, np.radians(pose), 0.0).kind == "ok"
    q = list(pose)
    q[i] = edge + (1e-3 if edge == hi else -1e-3)
    out = check_pose(P, q, 0.0)
    assert out.kind == "limit" and out.parts == (name,)
    assert out.message == f"{name} would be {q[i]:.2f} deg, outside its range {lo:g}..{hi:g} deg"
    with pytest.raises(JointLimitError) as info:
        out.raise_if_unsafe()
    assert info.value.joint == name and info.value.result is out


def test_shoulder_at_its_lowest_is_in_range_but_hits_the_table():
    r = check_pose(P, (0, -35, 0, 0, 0), 0)
    assert r.kind == "collision" and r.parts[1] == "table"
    assert check_pose(P, (0, -35.001, 0, 0, 0), 0).kind == "limit"


def test_grip_range_at_the_boundary():
    assert check_pose(P, (0, 0, 0, 0, 0), 0.0) and check_pose(P, (0, 0, 0, 0, 0), 76.2)
    wide = check_pose(P, (0, 0, 0, 0, 0), 76.3)
    assert wide.kind == "limit" and wide.parts == ("grip",) and "76.30 mm" in wide.message
    assert check_pose(P, (0, 0, 0, 0, 0), -0.1).kind == "limit"


def test_a_limit_wins_over_a_collision_and_nan_is_out_of_range():
    r = check_pose(P, (0, -40, 0, 0, 0), 0)  # below the table too, but unreachable first
    assert r.kind == "limit" and r.parts == ("shoulder",)
    assert check_pose(P, (0, float("nan"), 0, 0, 0), 0).kind == "limit"
    with pytest.raises(ValueError, match="5 joint angles"):
        check_pose(P, (0, 0, 0), 0)


# --- drawing and the profile -----------------------------------------------------------------


def test_capsules_follow_the_kinematics():
    q = (30, 40, -70, -20, 45)
    grip = 40.0
    caps = {c.name: c for c in collision_capsules(P, q, grip)}
    _, shoulder, elbow, wrist, tip = ARM.joint_points(np.radians(q))
    np.testing.assert_allclose(caps["upper arm"].p0, shoulder, atol=1e-9)
    np.testing.assert_allclose(caps["upper arm"].p1, elbow, atol=1e-9)
    np.testing.assert_allclose(caps["forearm"].p1, wrist, atol=1e-9)
    left, right = caps["left finger"], caps["right finger"]
    middle = (np.add(left.p1, right.p1)) / 2
    approach = ARM.fkine(np.radians(q))[:3, 2]
    np.testing.assert_allclose(middle + C.finger_radius_mm * approach, tip, atol=1e-9)
    gap = np.linalg.norm(np.subtract(left.p0, right.p0)) - 2 * C.finger_radius_mm
    assert gap == pytest.approx(grip)


def test_dimensions_come_from_the_profile_file(tmp_path):
    text = PROFILE_TEXT
    q = hand_down(250, 8.0)
    assert check_pose(P, q, 0)
    f = tmp_path / "lab.toml"
    f.write_text(text.replace("table_margin_mm = 5.0", "table_margin_mm = 10.0"))
    r = check_pose(load_profile(f), q, 0)
    assert r.kind == "collision" and "keep it 10 mm clear" in r.message


@pytest.mark.parametrize(
    ("old", "new", "key", "why"),
    [
        ("finger_length_mm = 45.0", "finger_length_mm = 100.0", "finger_length_mm", "shorter"),
        ("finger_radius_mm = 6.0", "finger_radius_mm = 30.0", "finger_length_mm", "thick"),
        ("base_top_mm = 177.8", "base_top_mm = -1.0", "base_top_mm", "above the table"),
        ("forearm_radius_mm = 19.0", "forearm_radius_mm = -2.0", "forearm_radius_mm", "zero"),
        ("path_step_mm = 3.0", "path_step_mm = 0.0", "path_step_mm", "at least 0.1 mm"),
    ],
)
def test_bad_collision_dimensions_are_refused(tmp_path, old, new, key, why):
    text = PROFILE_TEXT
    assert old in text
    f = tmp_path / "arm.toml"
    f.write_text(text.replace(old, new))
    with pytest.raises(ProfileError) as info:
        load_profile(f)
    assert info.value.key == f"collision.{key}" and why in str(info.value)
    assert info.value.line is not None


def test_a_pose_whose_counts_do_not_fit_16_bits_is_out_of_range():
    # a lab's geared-down roll: 100 half-steps per degree on motor 5 (-k5 (q234 - q5))
    joints = tuple(replace(j, steps_per_deg=100.0) if j.name == "roll" else j for j in P.joints)
    geared = replace(P, joints=joints)
    assert check_pose(geared, (0, 0, 0, 0, 300), 0)
    r = check_pose(geared, (0, 0, 0, 0, 340), 0)
    assert r.kind == "limit" and r.reason == "step_range"
    assert r.message == (
        "the wrist right motor would need 34000 half-steps; a counter holds -32768..32767"
    )
    with pytest.raises(StepRangeError):
        r.raise_if_unsafe()
