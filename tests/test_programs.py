"""Every file shipped in programs/ loads, and repeats the built-in defaults faithfully."""

from pathlib import Path

import numpy as np
import pytest

from tm_tui.core.arm import default_profile, load_profile
from tm_tui.core.dhfile import load_dh
from tm_tui.core.teachmover import teachmover_chain

PROGRAMS = Path(__file__).parents[1] / "programs"


@pytest.mark.parametrize("path", sorted((PROGRAMS / "profiles").glob("*.toml")), ids=str)
def test_profiles_load(path):
    load_profile(path)


def test_teachmover_profile_matches_builtin():
    assert load_profile(PROGRAMS / "profiles" / "teachmover.toml") == default_profile()


@pytest.mark.parametrize("path", sorted((PROGRAMS / "dh").glob("*.toml")), ids=str)
def test_dh_tables_load(path):
    chain = load_dh(path)
    assert chain.n >= 1


def test_teachmover_dh_file_matches_builtin_chain():
    shipped = load_dh(PROGRAMS / "dh" / "teachmover.toml")
    builtin = teachmover_chain()
    rng = np.random.default_rng(0)
    for q in rng.uniform(-1, 1, (20, 5)):
        np.testing.assert_allclose(shipped.fkine(q), builtin.fkine(q), atol=1e-9)
    np.testing.assert_allclose(shipped.qlim, builtin.qlim, atol=1e-9)


def test_every_shipped_file_is_covered():
    known = {"profiles", "dh", "waypoints"}
    for sub in PROGRAMS.iterdir():
        assert sub.name in known, f"programs/{sub.name} has no loading test"


def test_installed_package_carries_its_builtin_defaults(tmp_path):
    """After `pip install .` (not editable) the built-in profile and tables still load.

    Runs from an empty folder so the checkout is not on sys.path; skipped where the package is
    not installed (a development venv), which CI's Quick start line always installs.
    """
    import subprocess
    import sys

    code = (
        "import tm_tui, sys; from tm_tui.core.arm import default_profile; "
        "print(tm_tui.__file__); print(default_profile().name)"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )
    if proc.returncode != 0 and "No module named 'tm_tui'" in proc.stderr:
        pytest.skip("tm_tui is not installed in this interpreter")
    assert proc.returncode == 0, proc.stderr
    where, name = proc.stdout.split("\n")[:2]
    assert "site-packages" in where and name == "Microbot TeachMover"
