"""The README stays true: its quick start, every command and option, every key.

The README is what a student reads first; these tests read it against the code (argparse's
parsers, the app's and panes' BINDINGS, `.ci/run`) so that a new command, option or key that is
not documented, or a documented one that no longer exists, fails with what is missing and where.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest
from textual.app import App
from textual.binding import Binding

from tm_tui.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def section(title: str) -> str:
    """The text of the README's `## title` section (up to the next `## `)."""
    match = re.search(rf"^## {re.escape(title)}\n(.*?)(?=^## |\Z)", README, re.M | re.S)
    assert match, f"README.md has no '## {title}' section"
    return match.group(1)


def table_rows(text: str) -> list[list[str]]:
    """The cells of every Markdown table row in text (header and rule rows left out)."""
    rows = []
    for line in text.splitlines():
        if not line.startswith("|") or re.fullmatch(r"[|\-\s:]+", line):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        if cells[0] not in ("key", "command", "folder"):
            rows.append(cells)
    return rows


# --- commands and options ---------------------------------------------------------------------


def subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {"": parser, **action.choices}


def command_rows() -> dict[str, str]:
    """{subcommand ('' for the app itself): its whole row} from the Commands table."""
    rows = {}
    for cells in table_rows(section("Commands")):
        usage = re.match(r"`tm-tui(?: ([a-z][\w-]*))?", cells[0])
        assert usage, f"README Commands table: row {cells[0]!r} does not start with `tm-tui"
        rows[usage.group(1) or ""] = " | ".join(cells)
    return rows


def options(parser: argparse.ArgumentParser) -> list[str]:
    """Every option a user can type (the long spelling), --help aside."""
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction) or not action.option_strings:
            continue
        out.append(max(action.option_strings, key=len))
    return out


def usage(name: str) -> str:
    return f"`tm-tui {name}`" if name else "`tm-tui` (the app)"


def mentions(text: str, option: str) -> bool:
    # `--q` must not be found inside `--quick`
    return re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", text) is not None


def test_every_subcommand_has_a_row_and_every_row_is_a_subcommand() -> None:
    real = set(subparsers())
    documented = set(command_rows())
    missing = sorted(real - documented)
    stale = sorted(documented - real)
    where = "README.md, ## Commands table"
    assert not missing, f"{where}: no row for {', '.join(map(usage, missing))}"
    assert not stale, f"{where}: rows for commands that do not exist: {', '.join(stale)}"


def test_every_option_is_documented() -> None:
    rows = command_rows()
    intro = section("Commands").split("\n|", 1)[0]  # "Every command takes `--profile FILE`"
    missing = []
    for name, parser in subparsers().items():
        row = rows.get(name, "")
        # a command with its own section (emulate: *Without an arm*) may explain options there
        own = [s for s in re.findall(r"\*([A-Z][^*]+)\*", row) if f"## {s}\n" in README]
        text = " ".join([row, intro, *(section(s) for s in own)])
        missing += [f"{usage(name)}: {opt}" for opt in options(parser) if not mentions(text, opt)]
    where = "README.md, ## Commands"
    assert not missing, f"{where}: options not in their row:\n" + "\n".join(missing)


# --- keys -------------------------------------------------------------------------------------

NAMED = {
    "escape": "Esc",
    "enter": "Enter",
    "tab": "Tab",
    "space": "Space",
    "delete": "Delete",
    "backspace": "Backspace",
    "home": "Home",
    "end": "End",
    "pageup": "PgUp",
    "pagedown": "PgDn",
    "up": "↑",
    "down": "↓",
    "left": "←",
    "right": "→",
    "minus": "-",
    "plus": "+",
    "equals_sign": "=",
    "full_stop": ".",
    "greater_than_sign": ">",
    "less_than_sign": "<",
    "left_parenthesis": "(",
    "right_parenthesis": ")",
    "left_square_bracket": "[",
    "right_square_bracket": "]",
    "left_curly_bracket": "{",
    "right_curly_bracket": "}",
}


def readme_key(key: str) -> str:
    """How the README writes a Textual key: `ctrl+p` -> Ctrl+P, `left` -> ←, `shift+x` -> X."""
    *mods, base = key.split("+") if key != "plus" else ["plus"]
    if mods == ["shift"] and len(base) == 1:
        return base.upper()
    base = NAMED.get(base, base.upper() if re.fullmatch(r"f\d+", base) else base)
    if mods:
        base = base.upper() if len(base) == 1 else base
        return "+".join([*(m.capitalize() for m in mods), base])
    return base


def pane_classes() -> dict[str, list[type]]:
    """{README Keys subsection: the classes whose bindings it must list}: the app and every pane
    (with the grids and views inside it) the app mounts."""
    from tm_tui.ui.app import TmTuiApp
    from tm_tui.ui.command.pane import CommandPane
    from tm_tui.ui.dh.pane import DHAssistPane
    from tm_tui.ui.serial.pane import SerialPane
    from tm_tui.ui.serial.view import ConsoleView
    from tm_tui.ui.waypoints.grid import WaypointGrid
    from tm_tui.ui.waypoints.pane import WaypointsPane

    return {
        "Everywhere": [App, TmTuiApp],
        "Command pane": [CommandPane],
        "D-H Assist pane": [DHAssistPane],
        "Waypoints pane": [WaypointsPane, WaypointGrid],
        "Serial pane": [SerialPane, ConsoleView],
    }


def declared_keys(cls: type) -> list[tuple[str, str]]:
    """(key, what it does) for every binding cls itself declares (system ones, such as Ctrl+C
    telling you how to quit, are Textual's own and left out)."""
    out = []
    for b in cls.__dict__.get("BINDINGS", []):
        b = b if isinstance(b, Binding) else Binding(*b)
        if b.system:
            continue
        out += [(k.strip(), b.description) for k in b.key.split(",")]
    if cls is App:
        out.append((App.COMMAND_PALETTE_BINDING, "command palette"))
    return out


def key_subsections() -> dict[str, str]:
    """{"Command pane": its text, ...}: the Keys section cut at its `Title:` lines."""
    parts = re.split(r"^([A-Z][\w -]*?)(?: \(.*\))?:\n", section("Keys"), flags=re.M)
    return {parts[i]: parts[i + 1] for i in range(1, len(parts) - 1, 2)}


def written_keys(text: str) -> set[str]:
    """Every key a Keys subsection names: in backticks (`x`, `Ctrl+Z`), or bare in a table's
    key column or a sentence (Enter, PgUp), with `1` ... `6` and 'arrows' spelled out."""
    keys: set[str] = set()
    for span in re.findall(r"`([^`]+)`", text):
        keys.update(span.split())
    bare = re.sub(r"`[^`]+`", " ", text)
    keys.update(w.strip(",.;:()") for w in bare.split() if len(w.strip(",.;:()")) > 1)
    for lo, hi in re.findall(r"`(\d)` \.\.\. `(\d)`", text):
        keys.update(str(d) for d in range(int(lo), int(hi) + 1))
    if re.search(r"\barrows\b", text):
        keys.update("↑↓←→")
    return keys


def test_keys_section_has_a_table_per_pane() -> None:
    found = set(key_subsections())
    missing = sorted(set(pane_classes()) - found)
    assert not missing, f"README.md, ## Keys: no '{missing[0]}:' subsection (has {sorted(found)})"


@pytest.mark.parametrize("where", list(pane_classes()))
def test_every_key_is_in_the_keys_section(where: str) -> None:
    text = key_subsections().get(where, "")
    written = written_keys(text)
    missing = [
        f"{readme_key(key)} ({cls.__name__}: {what})"
        for cls in pane_classes()[where]
        for key, what in declared_keys(cls)
        if readme_key(key) not in written
    ]
    assert not missing, f"README.md, ## Keys, '{where}:' does not list: " + ", ".join(missing)


@pytest.mark.parametrize(
    ("key", "written"),
    [
        ("ctrl+p", "Ctrl+P"),
        ("f1", "F1"),
        ("left", "←"),
        ("shift+x", "X"),
        ("X", "X"),
        ("shift+up", "Shift+↑"),
        ("left_square_bracket", "["),
        ("plus", "+"),
        ("pageup", "PgUp"),
    ],
)
def test_key_names_are_written_as_the_readme_writes_them(key: str, written: str) -> None:
    assert readme_key(key) == written


# --- quick start ------------------------------------------------------------------------------


def test_quick_start_is_two_one_line_commands_and_ci_runs_the_second() -> None:
    blocks = re.findall(r"^```(\w*)\n(.*?)^```", section("Quick start"), re.M | re.S)
    assert len(blocks) == 2, f"README.md, ## Quick start: {len(blocks)} code blocks, not 2"
    for lang, body in blocks:
        assert lang in ("sh", "shell", "bash", "console"), (
            f"README.md, ## Quick start: a ```{lang} block; the commands are shell (```sh)"
        )
        lines = [line for line in body.splitlines() if line.strip()]
        assert len(lines) == 1, f"README.md, ## Quick start: {len(lines)} lines in {body!r}"
    ci = ROOT / ".ci" / "run"
    commands = [
        line.strip()
        for line in ci.read_text(encoding="utf-8").splitlines()
        if line.strip() and not line.lstrip().startswith(("#", "set ", "cd "))
    ]
    test_line = blocks[1][1].strip()
    assert commands == [test_line], (
        f".ci/run runs {commands}, but the README's second quick-start command is {test_line!r}"
    )
