"""The headless command line: output, JSON and exit codes, run as a user would run it."""

import json
from pathlib import Path

import pytest

from tests.cli_helpers import tm

ROOT = Path(__file__).parents[1]


def test_fk_json_home():
    out = json.loads(tm("fk", "--q", "0,0,0,0,0", "--json").stdout)
    assert out["tip_mm"] == pytest.approx([452.1, 0, 195])
    assert len(out["frames"]) == 6 and out["frames"][0]["name"] == "base"
    assert out["within_limits"] is True and out["pitch_deg"] == pytest.approx(0)


def test_fk_table_is_readable():
    text = tm("fk", "--q", "0,10,-20,5,0").stdout
    assert "x = 446.330 mm" in text and "pitch = -5.000 deg" in text
    for name in ("base", "trunk", "shoulder", "elbow", "pitch", "roll"):
        assert name in text


def test_fk_with_a_dh_file_and_limit_warning(tmp_path):
    out = json.loads(
        tm("fk", "--dh", "programs/dh/teachmover.toml", "--q", "0,150,0,0,0", "--json").stdout
    )
    assert out["within_limits"] is False and "shoulder" in out["limit_message"]


def test_ik_json_lists_branches_and_exit_3_when_unreachable():
    out = json.loads(tm("ik", "--xyz", "300,0,150", "--pitch", "-45", "--json").stdout)
    assert out["reachable"] and out["solutions"][0]["branch"] == "elbow up"
    fk = json.loads(
        tm("fk", "--q", ",".join(map(str, out["solutions"][0]["q_deg"])), "--json").stdout
    )
    assert fk["tip_mm"] == pytest.approx([300, 0, 150], abs=1e-6)
    bad = tm("ik", "--xyz", "900,0,150", "--json", ok=(3,))
    assert json.loads(bad.stdout)["reason"] == "too_far"
    assert "too far" in tm("ik", "--xyz", "900,0,150", ok=(3,)).stdout


@pytest.mark.parametrize(
    "args",
    [
        ("fk", "--q", "0,zero,0"),
        ("fk", "--q", "0,0,0"),
        ("ik", "--xyz", "1,2"),
        ("fk", "--q", "0,0,0,0,0", "--profile", "missing.toml"),
        ("fk", "--dh", "missing.toml", "--q", "0"),
        ("bench", "--only", "nonsense"),
    ],
)
def test_bad_arguments_exit_2_with_a_message(args):
    proc = tm(*args, ok=(2,))
    assert proc.stderr.strip()


def test_bench_prints_figures():
    proc = tm("bench", "--quick", "--only", "kinematics", "--json")
    names = [row["name"] for row in json.loads(proc.stdout)]
    assert any("FK batch" in n for n in names) and any("IK" in n for n in names)
