import os
from pathlib import Path

import pytest

# Hypothesis: deterministic and modest on the 2-core CI machine.
from hypothesis import settings

settings.register_profile("ci", max_examples=150, deadline=None, derandomize=True)
settings.register_profile("dev", max_examples=150, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")

PROGRAMS = Path(__file__).parents[1] / "programs"


def _journals_beside_examples() -> set[Path]:
    return {p for p in PROGRAMS.rglob(".*.tm-journal")}


@pytest.fixture(autouse=True)
def no_journal_beside_the_shipped_examples():
    """A test that edits a shipped example in place leaves its journal beside it, and every
    later run (and a student's first start) is then offered that 'unsaved work': a test edits
    a copy of its own instead. The test that leaves one fails, and the journal is removed."""
    before = _journals_beside_examples()
    yield
    left = _journals_beside_examples() - before
    for path in left:
        path.unlink(missing_ok=True)
    assert not left, f"this test left journals beside the shipped examples: {sorted(left)}"
