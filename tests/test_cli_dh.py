"""``tm-tui dh``: tables, matrices, exports and exit codes, run as a user would run it."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from tests.cli_helpers import tm as run_tm
from tm_tui.core.dhexport import latex_table, markdown_table
from tm_tui.core.presets import load_preset, preset_keys

ROOT = Path(__file__).parents[1]


def tm(*args, ok=(0,)):
    return run_tm("dh", *args, ok=ok)


def test_json_matrices_match_the_chain():
    q_deg = [10, 20, -30, 40, 50]
    out = json.loads(tm("teachmover", "--q", ",".join(map(str, q_deg)), "--json").stdout)
    chain, q = load_preset("teachmover"), np.radians(q_deg)
    frames = chain.fkine_all(q)
    assert out["frames"] == 5 and out["within_limits"] and out["source"] == "preset teachmover"
    for i, m in enumerate(out["matrices"]):
        np.testing.assert_allclose(m["A"], chain.A(i, q[i]), atol=1e-12)
        np.testing.assert_allclose(m["T"], frames[i + 1], atol=1e-12)
    assert out["params"][3] == pytest.approx([0, 130, 0, 90])  # theta4 = q4 + 90
    home = json.loads(tm("programs/dh/teachmover.toml", "--q", "0,0,0,0,0", "--json").stdout)
    assert home["tip_mm"] == pytest.approx([452.1, 0, 195])


def test_json_table_of_a_file_with_a_prismatic_joint():
    out = json.loads(tm("programs/dh/stanford.toml", "--json").stdout)
    boom = out["links"][2]
    assert boom["joint"] == "prismatic" and boom["theta_deg"] == -90
    assert (boom["q_min_mm"], boom["q_max_mm"]) == (304.8, 1270)
    assert "matrices" not in out  # no --q, no matrices


def test_exports_are_what_the_pane_exports():
    chain = load_preset("puma560")
    assert tm("puma560", "--markdown").stdout == markdown_table(chain)
    q = [0, math.radians(45), 0, 0, 0, 0]
    assert tm("PUMA 560", "--latex", "--q", "0,45,0,0,0,0").stdout == latex_table(chain, q)


def test_plain_text_has_the_m_by_4_table_and_every_matrix():
    text = tm("scara", "--text", "--q", "0,0,100,0").stdout
    assert "d (mm)  theta (deg)  a (mm)  alpha (deg)" in text
    assert text.count("  A") == 4 and text.count("  T0") == 4
    assert "last frame origin: x = 600 mm, y = 0 mm, z = 287 mm" in text


def test_rich_view_warns_outside_limits_and_exports_warn_on_stderr():
    proc = tm("stanford", "--q", "0,0,0,0,0,0")
    assert "outside the joint limits: boom" in proc.stdout
    md = tm("stanford", "--markdown", "--q", "0,0,0,0,0,0")
    assert "boom" in md.stderr and "warning" not in md.stdout


def test_no_table_lists_the_presets():
    out = json.loads(tm("--json").stdout)
    assert [p["preset"] for p in out] == list(preset_keys())
    assert {p["preset"]: p["joints"] for p in out}["stanford"] == "RRPRRR"


def test_bad_file_reports_file_line_and_key(tmp_path):
    bad = tmp_path / "arm.toml"
    bad.write_text('format = "tm-tui-dh"\nversion = 1\n\n[[link]]\na_mm = "long"\n')
    proc = tm(str(bad), ok=(2,))
    assert f"{bad}, line 5, key 'link.1.a_mm'" in proc.stderr and "a number" in proc.stderr


@pytest.mark.parametrize(
    ("args", "why"),
    [
        (("nope.toml",), "no such file"),
        (("nope",), "neither a D-H table file nor a preset"),
        (("teachmover", "--q", "1,2"), "needs 5 joint values"),
    ],
)
def test_bad_arguments_exit_2(args, why):
    assert why in tm(*args, ok=(2,)).stderr
