"""The rules every reader of the files people keep shares (core/tomlio.py): arm profiles and
D-H tables are refused for the same reasons, with the same file/line/key, as programs."""

from pathlib import Path

import pytest

from tm_tui.core.arm import default_profile, load_profile
from tm_tui.core.dhfile import load_dh
from tm_tui.core.errors import FileFormatError
from tm_tui.core.program import load_program

PROGRAMS = Path(__file__).parents[2] / "programs"
PROFILE = default_profile()
READERS = {
    "profile": (PROGRAMS / "profiles" / "teachmover.toml", load_profile),
    "dh": (PROGRAMS / "dh" / "planar2r.toml", load_dh),
    "program": (
        PROGRAMS / "waypoints" / "pick_and_place.toml",
        lambda path: load_program(path, PROFILE),
    ),
}


def line_of(text: str, start: str, nth: int = 1) -> int:
    hits = [n for n, line in enumerate(text.splitlines(), 1) if line.startswith(start)]
    return hits[nth - 1]


CASES = [
    # (id, reader, old text, new text, key, fragment, the line the error names starts with)
    (
        "profile text with a control character",
        "profile",
        'name = "Microbot TeachMover"',
        'name = "Microbot\\tTeachMover"',
        "name",
        "one line of text without control characters",
        "name =",
    ),
    (
        "dh text with a control character",
        "dh",
        'name = "Planar 2R"',
        'name = "Planar\\u0007 2R"',
        "name",
        "one line of text without control characters",
        "name =",
    ),
    (
        "profile text too long",
        "profile",
        'name = "Microbot TeachMover"',
        f'name = "{"x" * 600}"',
        "name",
        "600 characters long; at most 500",
        "name =",
    ),
    (
        "dh number where text goes",
        "dh",
        'name = "Planar 2R"',
        "name = 2",
        "name",
        "expected text in quotes, got 2",
        "name =",
    ),
    (
        "profile whole number written with a point",
        "profile",
        "baud = 9600",
        "baud = 9600.0",
        "serial.baud",
        "expected a whole number, got 9600.0 (write 9600)",
        "baud =",
    ),
    (
        "profile missing key points at its table",
        "profile",
        "max_deg = 144.0\n",
        "",
        "joints.shoulder.max_deg",
        "missing",
        "[joints.shoulder]",
    ),
    (
        "dh missing key points at its link",
        "dh",
        "q_max_deg = 180.0\n",
        "",
        "link.1.q_max_deg",
        "give both limits or neither",
        "[[link]]",
    ),
]


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_every_reader_refuses_alike_naming_line_and_key(case, tmp_path):
    _, reader, old, new, key, fragment, line_start = case
    source, load = READERS[reader]
    text = source.read_text(encoding="utf-8")
    assert old in text
    bad = text.replace(old, new, 1)
    path = tmp_path / source.name
    path.write_text(bad, encoding="utf-8")
    with pytest.raises(FileFormatError) as info:
        load(path)
    err = info.value
    assert err.key == key and fragment in err.why, str(err)
    assert err.line == line_of(bad, line_start), str(err)
    assert str(path) in str(err) and f"line {err.line}" in str(err)


@pytest.mark.parametrize("reader", sorted(READERS))
def test_every_reader_lists_the_keys_it_knows(reader, tmp_path):
    source, load = READERS[reader]
    text = source.read_text(encoding="utf-8")
    path = tmp_path / source.name
    path.write_text(text.replace("version = 1\n", "version = 1\nauthor = 'me'\n", 1))
    with pytest.raises(FileFormatError) as info:
        load(path)
    assert info.value.key == "author"
    assert "unknown key (expected one of: format, version, name" in info.value.why
