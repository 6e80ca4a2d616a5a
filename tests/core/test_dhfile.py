"""D-H table files: round trip, clear errors, atomic save."""

import math

import numpy as np
import pytest

from tm_tui.core.dh import DHChain, DHLink
from tm_tui.core.dhfile import dumps_dh, load_dh, loads_dh, save_dh
from tm_tui.core.errors import DHFileError
from tm_tui.core.teachmover import teachmover_chain


def test_round_trip_keeps_every_parameter(tmp_path):
    chain = DHChain(
        [
            DHLink(d=10, theta=0.5, a=20, alpha=-1.0, offset=0.25, qlim=(-1, 2), name="a"),
            DHLink(d=5, joint="prismatic", qlim=(0, 80), offset=3, name="b"),
        ],
        "modified",
        name="test arm",
    )
    f = tmp_path / "t.toml"
    save_dh(chain, f)
    back = load_dh(f)
    assert back.convention == "modified" and back.name == "test arm"
    for q in ([0, 0], [0.3, 40]):
        np.testing.assert_allclose(back.fkine(q), chain.fkine(q), atol=1e-9)
    assert dumps_dh(back) == f.read_text()


def test_teachmover_table_round_trips():
    chain = teachmover_chain()
    back = loads_dh(dumps_dh(chain))
    np.testing.assert_allclose(back.fkine([0] * 5)[:3, 3], [452.1, 0, 195], atol=1e-9)


HEAD = 'format = "tm-tui-dh"\nversion = 1\n'


@pytest.mark.parametrize(
    ("body", "key", "why"),
    [
        ('[[link]]\njoint = "prismatic"\nd_mm = 1\n', "link.1.q_min_mm", "finite limits"),
        ("[[link]]\nq_min_deg = 1\n", "link.1.q_max_deg", "both limits"),
        ("[[link]]\nq_min_mm = 1\nq_max_mm = 2\n", "link.1.q_min_mm", "q_min_deg"),
        ('[[link]]\na_mm = "x"\n', "link.1.a_mm", "expected a number"),
        ("[[link]]\nq_min_deg = 5\nq_max_deg = 1\n", "link.1.q_min_deg", "above"),
        ('[[link]]\njoint = "ball"\n', "link.1.joint", "revolute"),
        ('convention = "craig"\n[[link]]\n', "convention", "standard"),
        ("", "link", "at least one"),
        ("[[link]]\n[[link]]\nalpha = 3\n", "link.2.alpha", "unknown key"),
        # hostile numbers: two 1e308 mm links made every transform infinite
        ("[[link]]\na_mm = 1e308\n[[link]]\na_mm = 1e308\n", "link.1.a_mm", "within ±10000 mm"),
        ("[[link]]\nd_mm = -2e4\n", "link.1.d_mm", "within ±10000 mm"),
        ("[[link]]\ntheta_deg = 1e300\n", "link.1.theta_deg", "within ±360 deg"),
        ("[[link]]\nq_min_deg = -1e9\nq_max_deg = 1\n", "link.1.q_min_deg", "±720 deg"),
        ("[[link]]\nalpha_deg = nan\n", "link.1.alpha_deg", "finite"),
    ],
)
def test_bad_tables_are_reported(body, key, why):
    with pytest.raises(DHFileError) as info:
        loads_dh(HEAD + body, "arm.toml")
    assert info.value.key == key and why in str(info.value)


def test_failed_save_leaves_the_old_file(tmp_path, monkeypatch):
    f = tmp_path / "t.toml"
    save_dh(DHChain([DHLink(a=1)]), f)
    before = f.read_text()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr("os.fsync", boom)
    with pytest.raises(OSError):
        save_dh(DHChain([DHLink(a=2)]), f)
    assert f.read_text() == before
    assert [p.name for p in tmp_path.iterdir()] == ["t.toml"]


def test_degrees_in_file():
    chain = loads_dh(HEAD + "[[link]]\ntheta_deg = 90\nalpha_deg = 90\na_mm = 10\n")
    assert chain.links[0].theta == pytest.approx(math.pi / 2)
