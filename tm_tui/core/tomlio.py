"""Reading and writing the TOML files people keep: clear errors, atomic saves.

Every file carries a ``format`` and ``version`` key. A bad file raises the caller's
``FileFormatError`` subclass naming the path, the line (when it can be found) and the key.
The readers of profiles, programs and D-H tables all check through ``key_error``,
``check_format``, ``reject_unknown``, ``require`` and ``require_tables``, so a rule added here
(finite numbers, one-line text, ...) holds for every file a person keeps.
"""

from __future__ import annotations

import errno
import math
import os
import re
import reprlib
import stat
import tempfile
import time
import tomllib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from tm_tui.core.errors import FileFormatError, TmTuiError

try:  # POSIX: tells a killed save's temporary file from a live one
    import fcntl
except ImportError:  # pragma: no cover - Windows: stale temporary files stay
    fcntl = None  # type: ignore[assignment]

_TEMP_SUFFIX = ".tmp"
_LINE_COL = re.compile(r"\(at line (\d+), column (\d+)\)")

# A file people keep is a few kB (a 9999-waypoint program is about 2 MB): anything far bigger is
# the wrong file, and reading it whole would only exhaust memory before saying so.
MAX_TEXT_BYTES = 16 * 1024 * 1024
# Tables and lists nest two or three deep in every format tm-tui reads; far deeper data is not
# one of its files, and Python code walking it (even printing it) would exhaust the stack.
MAX_NESTING = 32


def read_text_file(path: Path | str, error: type[FileFormatError]) -> str:
    """The UTF-8 text of a regular file (symlinks followed); anything else raises ``error``.

    Every file tm-tui reads comes through here (or ``read_file_bytes``), so each reader gets the
    same refusals and the same one-line reasons.
    """
    data = read_file_bytes(path, error)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise error(
            path, f"not a text file (byte 0x{data[exc.start]:02x} is not UTF-8)", line=line
        ) from None


def read_file_bytes(
    path: Path | str, error: type[FileFormatError], *, limit: int = MAX_TEXT_BYTES
) -> bytes:
    """The bytes of a regular file (symlinks followed), at most ``limit``; else ``error``.

    A FIFO, a terminal or a device such as /dev/zero is refused before it is opened, so a
    reader never blocks waiting for a writer nor reads for ever; a folder, a symlink loop, a
    missing or unreadable file each get a one-line reason.
    """
    path = Path(path)
    try:
        before = os.stat(path)
        if not stat.S_ISREG(before.st_mode):
            raise error(path, _not_a_file(before.st_mode))
        # O_NONBLOCK: should the path turn into a FIFO after the check, opening does not wait
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
        fd = os.open(path, flags)
    except OSError as exc:
        raise error(path, _os_reason(exc)) from None
    except ValueError:  # a NUL in the name (a typed path can hold one; no file name can)
        shown = str(path).replace("\0", "\\0")
        raise error(shown, "no such file (the name holds a NUL character)") from None
    try:
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode):
            raise error(path, _not_a_file(now.st_mode))
        too_big = f"too big for a tm-tui file (more than {_size(limit)})"
        if now.st_size > limit:
            raise error(path, too_big)
        chunks = []
        total = 0
        while chunk := os.read(fd, 1 << 16):  # bounded even if the file grows while we read
            total += len(chunk)
            if total > limit:
                raise error(path, too_big)
            chunks.append(chunk)
    except OSError as exc:
        raise error(path, _os_reason(exc)) from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def _not_a_file(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "is a folder, not a file"
    kind = (
        "a named pipe (FIFO)"
        if stat.S_ISFIFO(mode)
        else "a device"
        if stat.S_ISCHR(mode) or stat.S_ISBLK(mode)
        else "a socket"
        if stat.S_ISSOCK(mode)
        else "not a regular file"
    )
    return f"is {kind}, not a regular file: give the path of a saved file"


def _os_reason(exc: OSError) -> str:
    reasons = {
        errno.ENOENT: "no such file",
        errno.ENOTDIR: "no such file (a part of the path is not a folder)",
        errno.ELOOP: "a symbolic link loop (the link points, in the end, to itself)",
        errno.EACCES: "permission denied",
        errno.EPERM: "permission denied",
        errno.EISDIR: "is a folder, not a file",
        errno.ENAMETOOLONG: "the file name is too long",
    }
    return reasons.get(exc.errno, f"cannot be read ({exc.strerror or exc})")


def _size(n: int) -> str:
    return f"{n / (1024 * 1024):.0f} MB" if n >= 1024 * 1024 else f"{n} bytes"


def parse_toml(text: str, path: object, error: type[FileFormatError]) -> dict[str, Any]:
    """Parse TOML text; a syntax error becomes ``error`` with the line it occurred on.

    Besides TOML's own errors, refuses what tomllib lets through or dies on: nesting deeper
    than ``MAX_NESTING`` (RecursionError in tomllib from about 1000 levels), integers with
    thousands of digits (ValueError) and text holding a lone surrogate (cannot be saved).
    """
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = _LINE_COL.search(msg)
        line = int(m.group(1)) if m else None
        why = _LINE_COL.sub("", msg).strip() or "not valid TOML"
        raise error(path, f"not valid TOML: {why}", line=line) from None
    except RecursionError:
        raise error(path, f"not valid TOML: nested too deeply (at most {MAX_NESTING})") from None
    except ValueError as exc:  # a number too long for Python's int conversion limit
        raise error(path, f"not valid TOML: {str(exc).split(':')[0]}") from None
    why = _odd_data(data)
    if why:
        raise error(path, f"not valid TOML: {why}")
    return data


def _odd_data(data: Any) -> str | None:
    """Why parsed data cannot be one of our files (too deep, a lone surrogate), else None."""
    stack = [(data, 0)]
    while stack:  # iterative: the point is not to recurse on hostile nesting
        value, depth = stack.pop()
        if depth > MAX_NESTING:
            return f"nested too deeply (at most {MAX_NESTING})"
        if isinstance(value, dict):
            for key, item in value.items():
                if _has_surrogate(key):
                    return f"the key {show_value(key)} holds an escape that is not a character"
                stack.append((item, depth + 1))
        elif isinstance(value, list):
            stack.extend((item, depth + 1) for item in value)
        elif isinstance(value, str) and _has_surrogate(value):
            return f"the text {show_value(value)} holds an escape that is not a character"
    return None


def _has_surrogate(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


_SHORT = reprlib.Repr()
_SHORT.maxstring = 40
_SHORT.maxother = 40
_SHORT.maxlevel = 2
_SHORT.maxlist = _SHORT.maxdict = 4


def show_value(value: object) -> str:
    """A value for an error message: short, and safe on hostile data (deep, huge, surrogates)."""
    return _SHORT.repr(value).encode("ascii", "backslashreplace").decode("ascii")


def read_toml(path: Path | str, error: type[FileFormatError]) -> tuple[dict[str, Any], str]:
    """Read and parse a TOML file; returns (data, text) so later checks can find lines."""
    text = read_text_file(path, error)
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


Fail = Callable[[str, str], Exception]
"""Builds a reader's error from a dotted key (``waypoint.3.speed``) and why it is refused."""

MAX_TEXT = 500  # characters in any text value (a name, a description, a note)


def key_error(error: type[FileFormatError], path: object, text: str) -> Fail:
    """The ``fail`` of one file: its errors name the path, the key and the key's line. A key
    that is not in the text (a missing one) points at the nearest table holding it (its
    ``[[waypoint]]`` or ``[joints.elbow]`` header), when there is one."""

    def fail(key: str, why: str) -> FileFormatError:
        line = None
        parts = key.split(".")
        while parts and line is None:
            line = key_line(text, ".".join(parts))
            parts.pop()
        return error(path, why, key=key, line=line)

    return fail


def require(
    data: Mapping[str, Any],
    key: str,
    kind: type | tuple[type, ...],
    *,
    where: str,
    fail: Fail,
    default: Any = ...,
    check: Callable[[Any], str | None] | None = None,
) -> Any:
    """Fetch ``data[key]`` checking its type; ``fail(dotted_key, why)`` builds the error.

    Integers are accepted where floats are expected, and every number must be finite;
    booleans never count as numbers; text is one line of at most ``MAX_TEXT`` characters.
    ``check`` is the caller's own rule for a value of the right type (why not, or None),
    applied before the general ones so its more specific reason wins.
    """
    dotted = f"{where}.{key}" if where else key
    if key not in data:
        if default is not ...:
            return default
        raise fail(dotted, "missing")
    value = data[key]
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if float in kinds and isinstance(value, int) and not isinstance(value, bool):
        try:
            value = float(value)
        except OverflowError:  # TOML integers may have thousands of digits
            why = f"expected a number of a sensible size, got {show_value(value)}"
            raise fail(dotted, why) from None
    elif isinstance(value, bool) and bool not in kinds:
        raise fail(dotted, f"expected {_kind_name(kinds)}, got {show_value(value)}")
    elif not isinstance(value, kinds):
        why = f"expected {_kind_name(kinds)}, got {show_value(value)}"
        if int in kinds and isinstance(value, float) and value.is_integer():
            why += f" (write {int(value)})"
        raise fail(dotted, why)
    why = check(value) if check is not None else None
    if why:
        raise fail(dotted, why)
    if isinstance(value, float) and not math.isfinite(value):
        raise fail(dotted, f"expected a finite number, got {value!r}")
    if isinstance(value, str):
        why = text_problem(value, key)
        if why:
            raise fail(dotted, why)
    return value


def text_problem(value: str, what: str) -> str | None:
    """Why ``value`` cannot be a text value of a file (too long, not one line), else None."""
    if len(value) > MAX_TEXT:
        return f"{what} is {len(value)} characters long; at most {MAX_TEXT} are kept"
    if any(ord(c) < 32 or ord(c) == 127 for c in value):
        return f"{what} must be one line of text without control characters"
    return None


def reject_unknown(
    table: Mapping[str, Any], known: Iterable[str], *, where: str, fail: Fail, hint: str = ""
) -> None:
    """Refuse the first key of ``table`` that is not ``known`` (a typo, or another format's),
    listing the keys that are; ``hint`` adds why a likely one is not among them."""
    known = tuple(known)
    for key in table:
        if key not in known:
            why = f"unknown key (expected one of: {', '.join(known)})"
            raise fail(f"{where}.{key}" if where else key, f"{why}; {hint}" if hint else why)


def require_tables(
    data: Mapping[str, Any], key: str, *, most: int, need: str, fail: Fail
) -> list[dict[str, Any]]:
    """The ``[[key]]`` array of tables (one table per ``key``: a waypoint, a link): present,
    not empty (``need`` says why one is needed), each entry a table, at most ``most``."""
    noun = key
    rows = data.get(key)
    if rows is None:
        raise fail(key, f"missing: {need}")
    if not isinstance(rows, list):
        raise fail(key, f"expected [[{key}]] tables, one per {noun}")
    if not rows:
        raise fail(key, need)
    if len(rows) > most:
        raise fail(key, f"{len(rows)} {noun}s; at most {most} are supported")
    for number, row in enumerate(rows, start=1):
        if not isinstance(row, dict):
            raise fail(f"{key}.{number}", f"expected a table: [[{key}]] holds one {noun}")
    return rows


def _kind_name(kinds: tuple[type, ...]) -> str:
    names = {
        float: "a number",
        int: "a whole number",
        str: "text in quotes",
        bool: "true or false",
        list: "a list",
        dict: "a table",
    }
    return " or ".join(names.get(k, k.__name__) for k in kinds)


def check_format(data: Mapping[str, Any], expected: str, max_version: int, fail: Fail) -> int:
    """Check the ``format`` and ``version`` keys; returns the version."""
    fmt = data.get("format")
    if fmt != expected:
        raise fail("format", f'expected format = "{expected}", got {show_value(fmt)}')
    version = data.get("version")
    if not isinstance(version, int) or isinstance(version, bool) or version < 1:
        raise fail("version", f"expected a whole number >= 1, got {show_value(version)}")
    if version > max_version:
        raise fail(
            "version",
            f"version {version} is newer than this tm-tui understands ({max_version}); "
            "upgrade tm-tui to open it",
        )
    return version


class StaleFileError(TmTuiError):
    """The file on disk is no longer the one this session loaded or last saved: another
    program (or another tm-tui) changed it since. Nothing was written."""

    def __init__(self, path: Path, expected: FileStamp | None, current: FileStamp | None):
        self.path = path
        self.expected = expected
        self.current = current
        if current is None:
            why = "has been deleted or moved since it was opened"
        elif expected is None:
            why = "has been created by someone else since"
        else:
            when = time.strftime("%H:%M:%S", time.localtime(current.mtime_ns / 1e9))
            why = f"has been changed by someone else since it was opened (at {when})"
        super().__init__(f"{path} {why}")


@dataclass(frozen=True)
class FileStamp:
    """What a file on disk was when this session read or wrote it: size, mtime and a hash of
    its bytes. The hash decides (an editor may keep the size, and mtime can repeat within its
    resolution); size and mtime say when and how it changed."""

    size: int
    mtime_ns: int
    sha256: str

    @classmethod
    def of(cls, path: Path | str) -> FileStamp | None:
        """The stamp of the file as it is now; None when there is no such file. Something that
        is not a readable regular file (a FIFO, a device, a folder) is never opened here (it
        could block for ever): its stamp has no hash, so it never matches a file's."""
        try:
            st = os.stat(path)
        except (FileNotFoundError, NotADirectoryError):
            return None
        except (OSError, ValueError):  # a symlink loop, a NUL in the name
            return cls(0, 0, "")
        try:
            digest = _sha256(read_file_bytes(path, FileFormatError))
        except FileFormatError:
            digest = ""
        return cls(st.st_size, st.st_mtime_ns, digest)

    def same_content(self, other: FileStamp | None) -> bool:
        return other is not None and bool(self.sha256) and other.sha256 == self.sha256


def _sha256(data: bytes) -> str:
    import hashlib  # here: only saving and the stale-file check need it (start-up stays light)

    return hashlib.sha256(data).hexdigest()


def same_file(a: Path | str, b: Path | str) -> bool:
    """True when two paths name the same file (after following links)."""
    try:
        return Path(a).resolve() == Path(b).resolve()
    except OSError:
        return Path(a) == Path(b)


# ``expect`` for a write that need not check what is on disk (a new export, a file the user
# just chose to replace)
UNCHECKED: Any = object()


def check_unchanged(path: Path | str, expect: FileStamp | None) -> None:
    """Raise ``StaleFileError`` unless the file is still what ``expect`` recorded (None: it
    must not exist)."""
    current = FileStamp.of(path)
    if expect is None:
        if current is not None:
            raise StaleFileError(Path(path), None, current)
    elif not expect.same_content(current):
        raise StaleFileError(Path(path), expect, current)


def atomic_write_text(path: Path | str, text: str, *, expect: Any = UNCHECKED) -> FileStamp:
    """Write text so the file is either the old one or the whole new one, never half of it.

    Writes a temporary file in the same folder, fsyncs it, then renames it over the target;
    returns the new file's stamp. The file keeps its permissions; a new file gets the usual
    ``0666 & ~umask``. With ``expect`` (a ``FileStamp``, or None for "must not exist yet")
    the file is checked just before the rename and ``StaleFileError`` raised, with nothing
    written, if someone else changed it since. Temporary files a killed save left behind are
    removed first.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    _remove_stale_temps(folder, path.name)
    fd, tmp = _locked_temp(folder, path.name)
    try:
        data = text.encode("utf-8")
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view) :]
        os.fsync(fd)
        try:
            mode = path.stat().st_mode & 0o777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.fchmod(fd, mode)
        if expect is not UNCHECKED:
            check_unchanged(path, expect)
        os.replace(tmp, path)
        st = os.fstat(fd)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
    finally:
        os.close(fd)
    try:  # make the rename itself durable
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass
    return FileStamp(st.st_size, st.st_mtime_ns, _sha256(data))


# A save's temporary file is held under an exclusive flock from its creation to its rename,
# and the lock dies with the process: a temp file nobody holds is one a killed save left.
def _locked_temp(folder: Path, name: str) -> tuple[int, str]:
    while True:
        fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=_TEMP_SUFFIX, dir=folder)
        if fcntl is None:
            return fd, tmp
        fcntl.flock(fd, fcntl.LOCK_EX)  # waits only while a cleaner looks at it
        if os.fstat(fd).st_nlink > 0:
            return fd, tmp
        os.close(fd)  # a cleaner took it for stale between mkstemp and the lock: again


def _remove_stale_temps(folder: Path, name: str) -> None:
    if fcntl is None:
        return
    pattern = re.compile(rf"^\.{re.escape(name)}\.[A-Za-z0-9_]{{8}}{re.escape(_TEMP_SUFFIX)}$")
    try:
        names = [n for n in os.listdir(folder) if pattern.match(n)]
    except OSError:
        return
    for stale in names:
        try:
            fd = os.open(folder / stale, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
        except OSError:
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)  # a live save is writing it
            continue
        try:
            os.unlink(folder / stale)
        except OSError:
            pass
        finally:
            os.close(fd)


def _umask() -> int:
    """The process umask, read without changing it where /proc allows (threads may be
    creating files)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def dumps_toml(data: Mapping[str, Any]) -> str:
    import tomli_w  # imported here: only saving needs it

    return tomli_w.dumps(data)
