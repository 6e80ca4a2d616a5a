"""Reading and writing the TOML files people keep: clear errors, atomic saves.

Every file carries a ``format`` and ``version`` key. A bad file raises the caller's
``FileFormatError`` subclass naming the path, the line (when it can be found) and the key.
"""

from __future__ import annotations

import os
import re
import tempfile
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from tm_tui.core.errors import FileFormatError

_LINE_COL = re.compile(r"\(at line (\d+), column (\d+)\)")


def parse_toml(text: str, path: object, error: type[FileFormatError]) -> dict[str, Any]:
    """Parse TOML text; a syntax error becomes ``error`` with the line it occurred on."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _LINE_COL.search(msg)
        line = int(m.group(1)) if m else None
        why = _LINE_COL.sub("", msg).strip() or "not valid TOML"
        raise error(path, f"not valid TOML: {why}", line=line) from None


def read_toml(path: Path | str, error: type[FileFormatError]) -> tuple[dict[str, Any], str]:
    """Read and parse a TOML file; returns (data, text) so later checks can find lines."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(path, "no such file") from None
    except IsADirectoryError:
        raise error(path, "is a folder, not a file") from None
    except PermissionError:
        raise error(path, "permission denied") from None
    except UnicodeDecodeError:
        raise error(path, "not a text file (it is not UTF-8)") from None
    return parse_toml(text, path, error), text


def key_line(text: str, dotted: str) -> int | None:
    """Best-effort line number (1-based) of a dotted key such as ``joints.elbow.min_deg``.

    Understands ``[table]`` headers, ``[[array]]`` headers (``waypoint.3.speed`` is the key in
    the third ``[[waypoint]]``) and top-level keys. Returns None when not found.
    """
    parts = dotted.split(".")
    table: list[str] = []
    counts: dict[str, int] = {}
    header = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*\]\]?")
    assign = re.compile(r"^\s*([A-Za-z0-9_\-\"']+)\s*=")
    best = None
    for n, raw in enumerate(text.splitlines(), start=1):
        m = header.match(raw)
        if m:
            name = m.group(2).strip()
            if m.group(1) == "[[":
                counts[name] = counts.get(name, 0) + 1
                table = [*name.split("."), str(counts[name])]
            else:
                table = name.split(".")
            if table == parts:
                best = n
            continue
        m = assign.match(raw)
        if m:
            key = m.group(1).strip("\"'")
            if [*table, key] == parts:
                return n
            if best is None and table == parts[: len(table)] and key == parts[len(table)]:
                best = n  # an inline table or array holding the key
    return best


def require(
    data: Mapping[str, Any],
    key: str,
    kind: type | tuple[type, ...],
    *,
    where: str,
    fail: Callable[[str, str], Exception],
    default: Any = ...,
) -> Any:
    """Fetch ``data[key]`` checking its type; ``fail(dotted_key, why)`` builds the error.

    Integers are accepted where floats are expected; booleans never count as numbers.
    """
    dotted = f"{where}.{key}" if where else key
    if key not in data:
        if default is not ...:
            return default
        raise fail(dotted, "missing")
    value = data[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if float in kinds and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if isinstance(value, bool) and bool not in kinds:
        raise fail(dotted, f"expected {_kind_name(kinds)}, got {value!r}")
    if not isinstance(value, kinds):
        raise fail(dotted, f"expected {_kind_name(kinds)}, got {value!r}")
    return value


def _kind_name(kinds: tuple[type, ...]) -> str:
    names = {
        float: "a number",
        int: "a whole number",
        str: "text",
        bool: "true or false",
        list: "a list",
        dict: "a table",
    }
    return " or ".join(names.get(k, k.__name__) for k in kinds)


def check_format(
    data: Mapping[str, Any], expected: str, max_version: int, fail: Callable[[str, str], Exception]
) -> int:
    """Check the ``format`` and ``version`` keys; returns the version."""
    fmt = data.get("format")
    if fmt != expected:
        raise fail("format", f'expected format = "{expected}", got {fmt!r}')
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise fail("version", f"expected a whole number >= 1, got {version!r}")
    if version > max_version:
        raise fail(
            "version",
            f"version {version} is newer than this tm-tui understands ({max_version}); "
            "upgrade tm-tui to open it",
        )
    return version


def atomic_write_text(path: Path | str, text: str) -> None:
    """Write text so the file is either the old one or the whole new one, never half of it.

    Writes a temporary file in the same folder, fsyncs it, then renames it over the target.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        if path.exists():
            os.chmod(tmp, path.stat().st_mode & 0o777)
        else:
            os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    try:  # make the rename itself durable
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def dumps_toml(data: Mapping[str, Any]) -> str:
    import tomli_w  # imported here: only saving needs it

    return tomli_w.dumps(data)
