"""The session journals each program edit to disk: the workbench tests get the same own journal
folder and own copy of ``programs/`` as the UI tests (see tests/ui/conftest.py)."""

from tests.ui.conftest import journal_folder, own_copy_of_the_examples  # noqa: F401
