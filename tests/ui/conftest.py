"""UI test fixtures. Every test here gets its own journal folder: the session journals each
program edit to disk, and a test must never leave (or find) unsaved work in the user's own
``~/.local/state/tm-tui``. It also runs in a folder of its own holding a copy of
``programs/``: a test that opens ``programs/waypoints/...`` and edits it journals beside that
copy, never beside the shipped example (where every later run would find it)."""

import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[2]


@pytest.fixture(autouse=True)
def journal_folder(tmp_path, monkeypatch):
    folder = tmp_path / "state"
    monkeypatch.setenv("XDG_STATE_HOME", str(folder))
    return folder / "tm-tui" / "journal"


@pytest.fixture(autouse=True)
def own_copy_of_the_examples(tmp_path, monkeypatch):
    work = tmp_path / "work"
    shutil.copytree(ROOT / "programs", work / "programs")
    monkeypatch.chdir(work)
    return work / "programs"
