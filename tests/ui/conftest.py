"""UI test fixtures. Every test here gets its own journal folder: the session journals each
program edit to disk, and a test must never leave (or find) unsaved work in the user's own
``~/.local/state/tm-tui``."""

import pytest


@pytest.fixture(autouse=True)
def journal_folder(tmp_path, monkeypatch):
    folder = tmp_path / "state"
    monkeypatch.setenv("XDG_STATE_HOME", str(folder))
    return folder / "tm-tui" / "journal"
