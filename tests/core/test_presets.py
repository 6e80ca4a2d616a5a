"""Built-in D-H presets: each matches its published kinematics and ships as an editable copy."""

import math
from pathlib import Path

import numpy as np
import pytest

from tm_tui.core.dhfile import load_dh
from tm_tui.core.presets import PRESETS, find_preset, load_preset, preset_keys, preset_text
from tm_tui.core.teachmover import teachmover_chain

PROGRAMS_DH = Path(__file__).parents[2] / "programs" / "dh"
RNG = np.random.default_rng(7)


@pytest.mark.parametrize("key", preset_keys())
def test_each_preset_ships_as_an_identical_editable_file(key):
    shipped = PROGRAMS_DH / f"{key}.toml"
    assert shipped.read_text(encoding="utf-8") == preset_text(key)
    a, b = load_dh(shipped), load_preset(key)
    assert a.n == b.n and a.name == b.name and a.convention == b.convention
    for q in RNG.uniform(-1, 1, (5, a.n)):
        np.testing.assert_array_equal(a.fkine(q), b.fkine(q))


def test_joint_types_and_sizes():
    kinds = {
        p.key: "".join("R" if lk.is_revolute else "P" for lk in load_preset(p.key).links)
        for p in PRESETS
    }
    assert kinds == {
        "teachmover": "RRRRR",
        "planar2r": "RR",
        "planar3r": "RRR",
        "scara": "RRPR",
        "stanford": "RRPRRR",
        "puma560": "RRRRRR",
    }
    for key in preset_keys():  # a prismatic joint always has finite limits
        for lk in load_preset(key).links:
            assert lk.is_revolute or lk.qlim is not None


def test_teachmover_preset_is_table_4_1():
    chain, ref = load_preset("teachmover"), teachmover_chain()
    np.testing.assert_allclose(chain.fkine([0] * 5)[:3, 3], [452.1, 0, 195], atol=1e-9)
    for q in RNG.uniform(-1.5, 1.5, (20, 5)):
        np.testing.assert_allclose(chain.fkine(q), ref.fkine(q), atol=1e-9)
    np.testing.assert_allclose(chain.qlim, ref.qlim, atol=1e-12)


def test_planar_arms_follow_the_textbook_closed_form():
    for key, lengths in (("planar2r", (250, 200)), ("planar3r", (250, 200, 100))):
        chain = load_preset(key)
        for q in RNG.uniform(-3, 3, (10, len(lengths))):
            angles = np.cumsum(q)
            x = sum(L * math.cos(t) for L, t in zip(lengths, angles, strict=True))
            y = sum(L * math.sin(t) for L, t in zip(lengths, angles, strict=True))
            np.testing.assert_allclose(chain.fkine(q)[:3, 3], [x, y, 0], atol=1e-9)


def test_scara_closed_form_quill_moves_down():
    chain = load_preset("scara")
    for t1, t2, d3, t4 in RNG.uniform([-0.8, -1.5, 0, -3], [0.8, 1.5, 210, 3], (10, 4)):
        T = chain.fkine([t1, t2, d3, t4])
        x = 325 * math.cos(t1) + 275 * math.cos(t1 + t2)
        y = 325 * math.sin(t1) + 275 * math.sin(t1 + t2)
        np.testing.assert_allclose(T[:3, 3], [x, y, 387 - d3], atol=1e-9)
        np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)  # tool points down
        phi = t1 + t2 - t4  # Spong: the tool's yaw, z being reversed
        np.testing.assert_allclose(T[:2, 0], [math.cos(phi), math.sin(phi)], atol=1e-12)


def test_stanford_arm_matches_spong_closed_form():
    # Spong et al.: o = (c1 s2 d3 - s1 d2, s1 s2 d3 + c1 d2, c2 d3); Corke's model adds the base
    # height 412 mm and a3 = 20.3 mm along x3 = (s1, -c1, 0)
    chain = load_preset("stanford")
    d2, a3, base = 154.0, 20.3, 412.0
    for t1, t2, d3 in RNG.uniform([-2.9, -2.9, 304.8], [2.9, 2.9, 1270], (10, 3)):
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        expect = [
            c1 * s2 * d3 - s1 * d2 + a3 * s1,
            s1 * s2 * d3 + c1 * d2 - a3 * c1,
            c2 * d3 + base,
        ]
        q = [t1, t2, d3, *RNG.uniform(-1, 1, 3)]  # the wrist does not move the wrist centre
        np.testing.assert_allclose(chain.fkine(q)[:3, 3], expect, atol=1e-9)


def test_puma560_matches_corkes_published_poses():
    chain = load_preset("puma560")
    # Robotics, Vision and Control: fkine(qz) t = (0.4521, -0.1500, 0.4318) and fkine(qr) t =
    # (0.0203, -0.1500, 0.8636) m with the base at the shoulder; ours stands 672 mm higher
    np.testing.assert_allclose(chain.fkine([0] * 6)[:3, 3], [452.1, -150.05, 1103.8], atol=1e-9)
    qr = [0, math.pi / 2, -math.pi / 2, 0, 0, 0]
    np.testing.assert_allclose(chain.fkine(qr)[:3, 3], [20.3, -150.05, 1535.6], atol=1e-9)
    assert np.degrees(chain.qlim[:, 1]).tolist() == pytest.approx([-45, 225])


@pytest.mark.parametrize(
    ("typed", "key"),
    [
        ("PUMA 560", "puma560"),
        ("planar-2r", "planar2r"),
        ("Stanford_Arm", "stanford"),
        ("SCARA", "scara"),
    ],
)
def test_presets_are_found_by_what_people_type(typed, key):
    assert find_preset(typed).key == key


def test_unknown_preset_names_the_choices():
    assert find_preset("kuka") is None
    with pytest.raises(KeyError, match="teachmover"):
        load_preset("kuka")
