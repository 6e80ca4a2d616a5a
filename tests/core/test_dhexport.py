"""Exports a student pastes into homework, and the elementary step-through of one frame."""

import math
import re

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.dh import DHChain, DHLink
from tm_tui.core.dhexport import (
    elementary_steps,
    latex_table,
    markdown_table,
    matrices_text,
    param_rows,
    params_text,
)
from tm_tui.core.presets import load_preset

TM = load_preset("teachmover")


def md_rows(text):
    return [
        [c.strip() for c in line.strip().strip("|").split("|")]
        for line in text.splitlines()
        if line.startswith("|")
    ]


def test_markdown_table_is_the_textbook_table():
    rows = md_rows(markdown_table(TM))
    assert rows[0] == ["i", "name", "joint", "di (mm)", "θi", "ai (mm)", "αi"]
    body = rows[2:]
    assert body[0] == ["1", "trunk", "R", "195", "θ1", "0", "90°"]
    assert body[3] == ["4", "pitch", "R", "0", "θ4 + 90°", "0", "90°"]
    assert body[4] == ["5", "roll", "R", "96.5", "θ5", "0", "0°"]


def test_markdown_at_a_configuration_shows_numbers_and_prismatic_variables():
    stanford = load_preset("stanford")
    sym = md_rows(markdown_table(stanford))[2:]
    assert sym[2][3] == "d3" and sym[2][4] == "-90°"  # the boom: d is the variable
    q = [math.radians(30), 0, 500, 0, 0, 0]
    text = markdown_table(stanford, q)
    assert "30°, 0°, 500 mm" in text
    num = md_rows(text)[2:]
    assert num[0][4] == "30°" and num[2][3] == "500"


def test_modified_convention_uses_craigs_columns():
    chain = DHChain(
        [DHLink(a=10, alpha=math.pi / 2), DHLink(d=5, joint="prismatic", qlim=(0, 9))], "modified"
    )
    rows = md_rows(markdown_table(chain))
    assert rows[0][3:] == ["α(i-1)", "a(i-1) (mm)", "θi", "di (mm)"]
    assert rows[2][3:] == ["90°", "10", "θ1", "0"]
    assert rows[3][3:] == ["0°", "0", "0°", "d2 + 5"]
    assert r"$\alpha_{i-1}$" in latex_table(chain)


def test_latex_table_compiles_in_principle():
    chain = DHChain([DHLink(a=1, name="arm_1 & co"), *TM.links], name="x")
    tex = latex_table(chain)
    assert tex.count(r"\begin{tabular}") == 1 and tex.rstrip().endswith(r"\end{tabular}")
    body = [line for line in tex.splitlines() if line.endswith(r"\\")]
    assert len(body) == 1 + chain.n  # header + one row per frame
    # 7 columns: six unescaped column separators on every line, the & in the name escaped
    assert all(len(re.findall(r"(?<!\\)&", line)) == 6 for line in body)
    assert r"arm\_1 \& co" in tex
    assert r"$\theta_{5} + 90^\circ$" in tex  # the TeachMover's pitch, now frame 5
    assert tex.count("$") % 2 == 0


def test_params_text_is_the_m_by_4_table_at_q():
    q = [0.1, -0.4, 0.7, 0.2, -1.0]
    lines = params_text(TM, q).splitlines()
    assert lines[0].split() == ["d", "(mm)", "theta", "(deg)", "a", "(mm)", "alpha", "(deg)"]
    values = np.array([[float(v) for v in line.split()] for line in lines[1:]])
    assert values.shape == (5, 4)
    expect = [[r.d, r.theta, r.a, r.alpha] for r in param_rows(TM, q)]
    np.testing.assert_allclose(values, expect, atol=1e-4)
    assert values[3, 1] == np.round(math.degrees(0.2) + 90, 4)  # theta includes the offset


def test_matrices_text_repeats_the_chain_exactly_to_3_decimals():
    q = [0.3, 0.5, -1.1, 0.4, 2.0]
    text = matrices_text(TM, q)
    numbers = [float(v) for v in re.findall(r"^\s+(-?\d.*)$", text, re.M) for v in v.split()]
    blocks = np.array(numbers).reshape(-1, 4, 4)
    frames = TM.fkine_all(q)
    for i in range(TM.n):
        np.testing.assert_allclose(blocks[2 * i], TM.A(i, q[i]), atol=5e-4)
        np.testing.assert_allclose(blocks[2 * i + 1], frames[i + 1], atol=5e-4)
    assert "frame 3 (elbow)" in text and "-0.000" not in text


angles = st.floats(-2 * math.pi, 2 * math.pi)
lengths = st.floats(-500, 500)


@given(d=lengths, theta=angles, a=lengths, alpha=angles, q=angles, modified=st.booleans())
def test_step_through_product_is_the_link_transform(d, theta, a, alpha, q, modified):
    chain = DHChain(
        [DHLink(d=d, theta=theta, a=a, alpha=alpha)], "modified" if modified else "standard"
    )
    steps = elementary_steps(chain, 0, q)
    np.testing.assert_allclose(steps[-1].frame, chain.A(0, q), atol=1e-12)
    running = np.eye(4)
    for s in steps:  # each intermediate frame is the product so far
        running = running @ s.matrix
        np.testing.assert_array_equal(s.frame, running)


def test_step_through_order_and_meaning():
    steps = elementary_steps(TM, 3, math.radians(10))  # the pitch frame at q4 = 10 deg
    assert [s.op for s in steps] == ["Rz", "Tz", "Tx", "Rx"]
    assert steps[0].label == "Rz(θ = 100°)" and "about z3" in steps[0].text
    assert steps[3].text.startswith("rotate α = 90° about x4")
    # a rotation about z keeps the origin; a translation keeps the axes
    np.testing.assert_array_equal(steps[0].frame[:3, 3], 0)
    roll = elementary_steps(TM, 4, 0.0)
    np.testing.assert_array_equal(roll[1].frame[:3, :3], roll[0].frame[:3, :3])
    assert roll[1].frame[2, 3] == 96.5
    craig = DHChain(TM.links, "modified")
    assert [s.op for s in elementary_steps(craig, 0, 0.0)] == ["Rx", "Tx", "Rz", "Tz"]
