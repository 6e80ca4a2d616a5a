"""Every file shipped in programs/ loads, and repeats the built-in defaults faithfully."""

from pathlib import Path

import numpy as np
import pytest

from tm_tui.core.arm import default_profile, load_profile
from tm_tui.core.dhfile import load_dh
from tm_tui.core.safety import check_pose
from tm_tui.core.teachmover import teachmover_chain

PROGRAMS = Path(__file__).parents[1] / "programs"


@pytest.mark.parametrize("path", sorted((PROGRAMS / "profiles").glob("*.toml")), ids=str)
def test_profiles_load(path):
    # a shipped profile is one the app can start with: it names its file, every joint range
    # holds home, and home (every joint 0, gripper closed) passes its own safety check
    profile = load_profile(path)
    assert profile.name and profile.source == str(path)
    assert all(lo < 0.0 <= hi or lo <= 0.0 < hi for lo, hi in profile.limits_deg)
    assert check_pose(profile, profile.home_deg, profile.grip.min_mm).ok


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


def _installed_editable(tmp_path) -> bool | None:
    """Whether tm-tui is installed in this interpreter as an editable (development) install;
    None if it is not installed at all. Asked from an empty folder, so the checkout's own
    ``tm_tui.egg-info`` is not what answers; pip records the install kind in direct_url.json."""
    import subprocess
    import sys

    code = (
        "import importlib.metadata as m, json, sys\n"
        "try:\n    d = m.distribution('tm-tui')\n"
        "except m.PackageNotFoundError:\n    sys.exit(3)\n"
        "info = json.loads(d.read_text('direct_url.json') or '{}')\n"
        "print(bool(info.get('dir_info', {}).get('editable')))"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )
    if proc.returncode == 3:
        return None
    assert proc.returncode == 0, proc.stderr
    return proc.stdout.strip() == "True"


def test_installed_package_carries_its_builtin_defaults(tmp_path):
    """After `pip install .` (not editable) the built-in profile and tables still load.

    Runs from an empty folder so the checkout is not on sys.path. Skipped where the package is
    not installed, or installed editable (a development venv: its files are the checkout's,
    so this says nothing about the wheel); CI's Quick start line installs it for real.
    """
    import subprocess
    import sys

    editable = _installed_editable(tmp_path)
    if editable is None:
        pytest.skip("tm_tui is not installed in this interpreter")
    if editable:
        pytest.skip(
            "tm-tui is an editable install here (pip install -e): this test checks the "
            "installed package, so it runs only after `pip install .`"
        )
    code = (  # the profile, and the app's stylesheet (package data in a sub-package)
        "import tm_tui, sys; from tm_tui.core.arm import default_profile; "
        "from tm_tui.ui.app import TmTuiApp; "
        "print(tm_tui.__file__); print(default_profile().name); "
        "print(TmTuiApp.CSS_PATH.read_text()[:2])"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stderr
    where, name, css = proc.stdout.split("\n")[:3]
    assert "site-packages" in where and name == "Microbot TeachMover" and css == "/*"
