"""The layering contract in pyproject.toml (import-linter): cli > commands > bench > ui >
workbench > emulator > protocol > core, and inside the app the panes apart above the shared
widgets. A new upward import (the session reaching for a widget, a pane for another pane) fails
here, with the import and its line named."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
LINT = (
    "import sys; from importlinter.cli import lint_imports; "
    "sys.exit(lint_imports(config_filename='pyproject.toml', no_cache=True, no_logo=True))"
)


def lint(tree: Path) -> subprocess.CompletedProcess:
    """lint-imports on the package found first in ``tree`` (the editable install comes after)."""
    return subprocess.run(
        [sys.executable, "-c", LINT],
        cwd=tree,
        env={"PYTHONPATH": str(tree), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
    )


def test_every_import_in_the_package_points_down_a_layer():
    out = lint(ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "2 kept, 0 broken" in out.stdout


@pytest.mark.parametrize(
    "module, upward, broken",
    [
        ("core/safety.py", "from tm_tui.workbench import session", "tm_tui.core is not allowed"),
        ("workbench/session.py", "from tm_tui.ui import app", "tm_tui.workbench is not allowed"),
        ("ui/app.py", "from tm_tui.commands import common", "tm_tui.ui is not allowed"),
        ("ui/dh/pane.py", "from tm_tui.ui.serial import pane", "tm_tui.ui.dh is not allowed"),
        ("ui/widgets/views.py", "from tm_tui.ui.command import pane", "tm_tui.ui.widgets is not"),
    ],
)
def test_an_upward_import_breaks_the_contract(tmp_path, module, upward, broken):
    shutil.copy(ROOT / "pyproject.toml", tmp_path)
    shutil.copytree(ROOT / "tm_tui", tmp_path / "tm_tui", ignore=shutil.ignore_patterns("*.pyc"))
    with (tmp_path / "tm_tui" / module).open("a") as f:
        f.write(f"\n\ndef _upward():\n    {upward}  # noqa\n")  # even inside a function
    out = lint(tmp_path)
    assert out.returncode == 1, out.stdout + out.stderr
    assert broken in out.stdout
