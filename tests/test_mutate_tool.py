"""tools/mutate.py, the mutation run: a mutant changes only a copy of the tree, a bug the tests
catch is killed, one they miss survives, and a snippet that is gone is reported as stale."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]


def load_tool():
    spec = importlib.util.spec_from_file_location("mutate_tool", ROOT / "tools" / "mutate.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("mutate_tool", module)
    spec.loader.exec_module(module)
    return module


def test_every_mutant_names_real_files_and_changes_something():
    tool = load_tool()
    for m in tool.MUTANTS:
        assert (ROOT / m.file).is_file(), m.id
        assert m.replacement != m.original and m.what, m.id
        assert m.tests and all((ROOT / t).exists() for t in m.tests), m.id


def test_killed_survived_and_stale_and_the_code_is_left_as_it_was(tmp_path, monkeypatch):
    tool = load_tool()
    monkeypatch.setenv("PYTEST_DISABLE_PLUGIN_AUTOLOAD", "1")  # the tiny tree needs none
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    code = "def add(a, b):\n    return a + b\n"
    (tmp_path / "pkg" / "mod.py").write_text(code)
    (tmp_path / "test_mod.py").write_text(
        "from pkg.mod import add\n\n\ndef test_add():\n    assert add(2, 3) == 5\n"
    )

    def mutant(original, replacement):
        return tool.Mutant("m", "pkg/mod.py", original, replacement, ("test_mod.py",), "a bug")

    killed = tool.run_one(tmp_path, mutant("a + b", "a - b"), timeout=60)
    assert killed.status == tool.KILLED and "test_add" in killed.detail
    survived = tool.run_one(tmp_path, mutant("a + b", "b + a"), timeout=60)
    assert survived.status == tool.SURVIVED
    stale = tool.run_one(tmp_path, mutant("a * b", "a / b"), timeout=60)
    assert stale.status == tool.STALE and "no longer in pkg/mod.py" in stale.detail
    assert (tmp_path / "pkg" / "mod.py").read_text() == code
    text, rate = tool.summary([killed, survived, stale], 1.0)
    assert rate == 50.0 and "1 stale" in text and "survived: m" in text
