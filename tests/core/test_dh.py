"""D-H chains: FK against an independent product of elementary transforms, both conventions."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.dh import DHChain, DHLink
from tm_tui.core.errors import JointLimitError


def rot_z(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def rot_x(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def reference_fk(rows, convention, q, base=None, tool=None):
    """Textbook definition, written independently of tm_tui.core.dh."""
    T = np.eye(4) if base is None else np.array(base, dtype=float)
    for (d, theta, a, alpha, joint, offset), qi in zip(rows, q, strict=True):
        if joint == "revolute":
            theta = theta + offset + qi
        else:
            d = d + offset + qi
        if convention == "standard":
            A = rot_z(theta) @ trans(0, 0, d) @ trans(a, 0, 0) @ rot_x(alpha)
        else:
            A = rot_x(alpha) @ trans(a, 0, 0) @ rot_z(theta) @ trans(0, 0, d)
        T = T @ A
    return T if tool is None else T @ tool


def make_chain(rows, convention, **kw):
    links = [DHLink(d=d, theta=t, a=a, alpha=al, joint=j, offset=o) for d, t, a, al, j, o in rows]
    return DHChain(links, convention, **kw)


angle = st.floats(-math.pi, math.pi, allow_nan=False)
length = st.floats(-500, 500, allow_nan=False)
row = st.tuples(
    length,
    angle,
    length,
    angle,
    st.sampled_from(["revolute", "prismatic"]),
    st.floats(-1, 1, allow_nan=False),
)


@st.composite
def tables(draw):
    rows = draw(st.lists(row, min_size=1, max_size=12))
    q = [draw(angle) if r[4] == "revolute" else draw(length) for r in rows]
    return rows, q


@given(tables(), st.sampled_from(["standard", "modified"]))
def test_fkine_matches_independent_product(table, convention):
    rows, q = table
    chain = make_chain(rows, convention)
    np.testing.assert_allclose(chain.fkine(q), reference_fk(rows, convention, q), atol=1e-9)


@given(tables(), st.sampled_from(["standard", "modified"]))
def test_fkine_all_and_batch_agree_with_single(table, convention):
    rows, q = table
    chain = make_chain(rows, convention)
    frames = chain.fkine_all(q)
    assert frames.shape == (len(rows) + 1, 4, 4)
    np.testing.assert_allclose(frames[0], np.eye(4))
    for i in range(1, len(rows) + 1):
        np.testing.assert_allclose(frames[i], reference_fk(rows[:i], convention, q[:i]), atol=1e-9)
    Q = np.array([q, np.zeros(len(q)), np.array(q) * 0.5])
    batch = chain.fkine_batch(Q)
    for k in range(3):
        np.testing.assert_allclose(batch[k], chain.fkine(Q[k]), atol=1e-9)
    np.testing.assert_allclose(chain.fkine_batch(Q, all_frames=True)[0], frames, atol=1e-9)


def test_link_transform_A_is_one_row_of_the_product():
    rows = [(10, 0.3, 20, 0.7, "revolute", 0.1), (5, -0.2, 15, -1.1, "prismatic", 2.0)]
    for conv in ("standard", "modified"):
        chain = make_chain(rows, conv)
        np.testing.assert_allclose(
            chain.A(0, 0.4) @ chain.A(1, 3.0), reference_fk(rows, conv, [0.4, 3.0]), atol=1e-12
        )


def test_base_and_tool_transforms_apply():
    rows = [(0, 0, 100, 0, "revolute", 0)]
    base, tool = trans(0, 0, 50), trans(0, 0, 10)
    chain = make_chain(rows, "standard", base=base, tool=tool)
    T = chain.fkine([math.pi / 2])
    np.testing.assert_allclose(T[:3, 3], [0, 100, 60], atol=1e-12)
    np.testing.assert_allclose(chain.fkine_batch(np.array([[math.pi / 2]]))[0], T, atol=1e-12)


def test_prismatic_joint_moves_along_z():
    chain = DHChain([DHLink(joint="prismatic", qlim=(0, 300))])
    np.testing.assert_allclose(chain.fkine([120.0])[:3, 3], [0, 0, 120])


def test_planar_2r_hand_checked():
    chain = DHChain([DHLink(a=100), DHLink(a=50)])
    np.testing.assert_allclose(
        chain.fkine([math.pi / 2, -math.pi / 2])[:3, 3], [50, 100, 0], atol=1e-12
    )


def test_jacobian_matches_finite_differences():
    rows = [
        (30, 0.2, 40, 0.5, "revolute", 0),
        (0, 0.1, 0, -0.9, "prismatic", 5),
        (10, 0, 60, 1.2, "revolute", 0.3),
    ]
    for conv in ("standard", "modified"):
        chain = make_chain(rows, conv)
        q = np.array([0.3, 20.0, -0.6])
        J = chain.jacob0(q)
        h = 1e-6
        for i in range(3):
            dq = np.zeros(3)
            dq[i] = h
            dp = (chain.fkine(q + dq)[:3, 3] - chain.fkine(q - dq)[:3, 3]) / (2 * h)
            np.testing.assert_allclose(J[:3, i], dp, atol=1e-5)


def test_manipulability_of_planar_2r_is_l1_l2_sin_q2():
    chain = DHChain([DHLink(a=2.0), DHLink(a=3.0)])
    assert chain.manipulability([0.3, 0.7], axes="trans") == pytest.approx(6 * math.sin(0.7))
    assert chain.manipulability([0.3, 0.0], axes="trans") == pytest.approx(0.0, abs=1e-12)


def test_within_limits_names_the_joint_and_edges_count_as_inside():
    chain = DHChain(
        [DHLink(name="base", qlim=(-1, 1)), DHLink(name="lift", joint="prismatic", qlim=(0, 100))]
    )
    assert chain.within_limits([1.0, 100.0])
    bad = chain.within_limits([0.0, 100.5])
    assert not bad and bad.joint == "lift" and bad.index == 1
    assert "lift" in bad.message and "mm" in bad.message
    with pytest.raises(JointLimitError, match="base"):
        chain.check_limits([1.2, 0.0])


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="convention"):
        DHChain([DHLink()], "craig")
    with pytest.raises(ValueError, match="revolute"):
        DHLink(joint="spherical")
    with pytest.raises(ValueError, match="expected 1 joint"):
        DHChain([DHLink()]).fkine([0, 0])
