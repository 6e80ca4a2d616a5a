"""The edit journal: nothing typed into a program or a D-H table is lost to a crash or a
dropped SSH session.

A journal follows one open document of a kind (``program``: a waypoint program; ``dh``: a D-H
table); the machinery below is the same for both, only the check of a recovered text differs
(``KINDS``). Every change to the open document is appended to a journal file and fsynced
before the edit returns. A clean save, or closing without unsaved changes, removes the
journal; anything else (a crash, ``kill -9``, a dropped SSH session, a power cut) leaves
it, and the next start finds it with ``find_recoverable(path)`` (one file) or
``find_all_recoverable()`` (everything this user left behind) and offers the work back.

Where journals live:

* beside the document: ``DIR/.NAME.toml.SESSION.tm-journal`` (a hidden file, easy to find by
  hand with ``ls -a``), with a small pointer in the state folder so a start without a file
  name can find it too;
* untitled documents, and documents in a folder tm-tui cannot write to, in the per-user state
  folder ``$XDG_STATE_HOME/tm-tui/journal/`` (default ``~/.local/state/tm-tui/journal/``; a
  relative ``XDG_STATE_HOME`` is invalid by the XDG spec and ignored).

Each session writes its own journal (``SESSION`` is the process id and a random token), so two
sessions never write the same file, and a session removes only its own journal, once its work
is saved or the user threw it away. A live session holds an exclusive ``flock`` on its journal;
the lock dies with the process, however it dies, which is how recovery tells a crashed
session's journal from a running one's.

The format is JSON lines: a header (with the document's kind), then one record per change
holding the whole document's file text (a few kB; whole snapshots make recovery trivially
correct); a change that leaves the file text as it was (a D-H joint moved) is not recorded. A torn
last line from a crash mid-write is ignored. After ``COMPACT_AFTER`` records the journal is
rewritten to one record, atomically.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import socket
import stat
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from tm_tui.core.arm import ArmProfile
from tm_tui.core.dhfile import loads_dh
from tm_tui.core.errors import ProgramFileError, TmTuiError
from tm_tui.core.program import Program, ProgramEditor, dumps_program, loads_program
from tm_tui.core.tomlio import FileStamp, read_file_bytes, read_text_file

try:  # POSIX: the lock that tells a live session from a crashed one
    import fcntl
except ImportError:  # pragma: no cover - Windows: journals work, liveness is by pid only
    fcntl = None  # type: ignore[assignment]

JOURNAL_SUFFIX = ".tm-journal"
POINTER_SUFFIX = ".tm-journal-ref"
JOURNAL_MAGIC = "tm-tui-journal"
JOURNAL_VERSION = 1
COMPACT_AFTER = 200
_SESSION = r"\d+-[0-9a-f]+"


class JournalError(TmTuiError):
    """The journal could not be written (disk full, permission denied, ...)."""


@dataclass(frozen=True)
class DocumentKind:
    """What a journal can hold: its name in the header, its noun in messages, and the check
    a recovered text must pass before it is restored (raises the kind's ``FileFormatError``)."""

    name: str
    noun: str
    check: Callable[[str, object, ArmProfile], object]


PROGRAM = DocumentKind(
    "program", "program", lambda text, path, profile: loads_program(text, profile, path)
)
DH_TABLE = DocumentKind("dh", "D-H table", lambda text, path, profile: loads_dh(text, path))
KINDS = {k.name: k for k in (PROGRAM, DH_TABLE)}


def state_dir() -> Path:
    """Per-user folder for untitled documents' journals and pointers to the others."""
    base = os.environ.get("XDG_STATE_HOME", "")
    if not os.path.isabs(base):  # unset, empty or relative: the XDG spec says ignore it
        base = os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "tm-tui" / "journal"


def _sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _file_sha(path: Path | None) -> str | None:
    if path is None:
        return None
    try:
        return _sha(read_file_bytes(path, ProgramFileError))
    except ProgramFileError:  # gone, a folder, a FIFO or a device: not the file it started from
        return None


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _lock(fd: int) -> bool:
    """Take the exclusive lock without waiting; False when another process holds it."""
    if fcntl is None:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _sync(fd: int) -> None:
    (getattr(os, "fdatasync", None) or os.fsync)(fd)


def _line(obj: dict) -> bytes:
    return (json.dumps(obj, ensure_ascii=False, separators=(",", ":")) + "\n").encode("utf-8")


def _beside_name(program_path: Path, session: str) -> Path:
    return program_path.parent / f".{program_path.name}.{session}{JOURNAL_SUFFIX}"


def _state_name(folder: Path, program_path: Path | None, session: str, kind: str) -> Path:
    if program_path is None:
        untitled = "untitled" if kind == PROGRAM.name else f"untitled-{kind}"
        return folder / f"{untitled}.{session}{JOURNAL_SUFFIX}"
    digest = hashlib.sha1(str(program_path).encode()).hexdigest()[:10]
    return folder / f"{program_path.stem}-{digest}.{session}{JOURNAL_SUFFIX}"


class Journal:
    """The journal of one open document (a program, or a D-H table: ``kind``) in one session.

    Nothing touches the disk until the first change. ``record_text`` appends and fsyncs;
    ``saved`` (a clean save) and ``discard`` (the user threw the changes away) remove this
    session's journal; ``close`` releases it but keeps it for recovery.
    """

    def __init__(
        self,
        program_path: Path | str | None,
        *,
        base_text: str | None = None,
        state_folder: Path | str | None = None,
        kind: DocumentKind = PROGRAM,
    ):
        self.kind = kind
        self.program_path = Path(program_path).resolve() if program_path else None
        self.state_folder = Path(state_folder) if state_folder else state_dir()
        self.session = f"{os.getpid()}-{secrets.token_hex(4)}"
        if base_text is not None:
            self._base = _sha(base_text.encode("utf-8"))
        else:
            self._base = _file_sha(self.program_path)
        self.path: Path | None = None  # the journal file, once it exists
        self._pointer: Path | None = None
        self._fd: int | None = None
        self._records = 0  # in the file now
        self._seq = 0  # changes recorded this session
        self._last: str | None = None  # the text of the last record
        self.problem: str | None = None  # the last write failure, for the UI to show

    # --- writing ------------------------------------------------------------------------------

    def _header(self) -> dict:
        return {
            "journal": JOURNAL_MAGIC,
            "version": JOURNAL_VERSION,
            "kind": self.kind.name,
            "program_path": str(self.program_path) if self.program_path else None,
            "base_sha256": self._base,
            "started": time.time(),
            "pid": os.getpid(),
            "host": socket.gethostname(),
        }

    def _create(self, target: Path, lines: list[bytes]) -> int:
        """Write ``lines`` to ``target`` atomically, returning an fd that holds its lock.

        The file is written and locked under a temporary name, then renamed: another process
        looking for crashed sessions never sees it unlocked.
        """
        tmp = target.with_name(target.name + ".tmp")
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC | os.O_APPEND, 0o600)
        try:
            _lock(fd)
            os.write(fd, b"".join(lines))
            _sync(fd)
            os.replace(tmp, target)
        except BaseException:
            os.close(fd)
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
        _fsync_dir(target.parent)
        return fd

    def _open(self, first: bytes) -> None:
        header = _line(self._header())
        targets = []
        if self.program_path is not None:
            targets.append(_beside_name(self.program_path, self.session))
        targets.append(
            _state_name(self.state_folder, self.program_path, self.session, self.kind.name)
        )
        errors = []
        for target in targets:
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                self._fd = self._create(target, [header, first])
            except OSError as exc:  # a read-only folder: try the state folder
                errors.append(f"{target.parent}: {exc.strerror or exc}")
                continue
            self.path = target
            self._records = 1
            if target.parent != self.state_folder:
                self._write_pointer()
            return
        raise JournalError(
            "cannot write the edit journal (" + "; ".join(errors) + "): "
            "a crash would lose the unsaved edits, save soon"
        )

    def _write_pointer(self) -> None:
        """A pointer in the state folder, so a start without a file name finds this journal."""
        assert self.path is not None
        pointer = self.state_folder / f"{self.session}{POINTER_SUFFIX}"
        try:
            pointer.parent.mkdir(parents=True, exist_ok=True)
            pointer.write_text(str(self.path.resolve()) + "\n", encoding="utf-8")
            self._pointer = pointer
        except OSError:
            self._pointer = None  # recovery by file name still works

    def record(self, program: Program, label: str) -> None:
        """Append the program as it is after ``label``, durably (fsync) before returning."""
        self.record_text(dumps_program(program), label)

    def record_text(self, text: str, label: str, *, force: bool = False) -> None:
        """Append the document's file text after ``label``, durably (fsync) before returning;
        nothing (unless ``force``) when the text is what the file or the last record holds."""
        if not force:
            if self._fd is None and self._base is not None and _sha(text.encode()) == self._base:
                return  # still what the file holds (a D-H joint moved): nothing to keep yet
            if text == self._last and self._fd is not None:
                return
        self._seq += 1
        line = _line({"n": self._seq, "time": time.time(), "label": label, "text": text})
        try:
            if self._fd is None:
                self._open(line)
            elif self._records >= COMPACT_AFTER:
                self._compact(line)
            else:
                os.write(self._fd, line)
                _sync(self._fd)
                self._records += 1
        except JournalError as exc:
            self.problem = str(exc)
            raise
        except OSError as exc:
            self.problem = (
                f"cannot write the edit journal {self.path}: {exc.strerror or exc}; "
                "a crash would lose the unsaved edits, save soon"
            )
            # a half-written line may be left behind: start the file afresh next time (every
            # record is a whole snapshot, so nothing is lost by that)
            self.close()
            raise JournalError(self.problem) from None
        self._last = text
        self.problem = None

    def _compact(self, last: bytes) -> None:
        assert self.path is not None and self._fd is not None
        fd = self._create(self.path, [_line(self._header()), last])
        os.close(self._fd)
        self._fd = fd
        self._records = 1

    # --- ending -------------------------------------------------------------------------------

    def _remove(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        for p in (self.path, self._pointer):
            if p is not None:
                p.unlink(missing_ok=True)
        if self.path is not None:
            _fsync_dir(self.path.parent)
        self.path = self._pointer = None
        self._records = 0
        self._last = None

    def saved(self, program_path: Path | str | None = None, text: str | None = None) -> None:
        """After a clean save: the journal goes; later edits start a new one from ``text``."""
        self._remove()
        if program_path is not None:
            self.program_path = Path(program_path).resolve()
        self._base = (
            _sha(text.encode("utf-8")) if text is not None else _file_sha(self.program_path)
        )

    def discard(self) -> None:
        """The user threw the unsaved changes away: remove the journal."""
        self._remove()

    def close(self) -> None:
        """Release the journal but keep it (the document had unsaved changes)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None
        self._last = None

    def __del__(self) -> None:  # an fd must not outlive the object
        try:
            self.close()
        except Exception:
            pass

    # --- wiring to an editor ------------------------------------------------------------------

    def attach(
        self, document, on_problem: Callable[[str], None] | None = None
    ) -> Callable[[], None]:
        """Record every change of ``document`` (a ``ProgramEditor`` or a ``DHTable``: both
        have ``path``, ``file_text()`` and ``subscribe``); clear the journal when it saves.

        A failing write never undoes the user's edit: it sets ``problem`` and calls
        ``on_problem`` so the UI can warn that the work is not being journaled.
        """

        def listen(kind: str, change, _document) -> None:
            if kind == "saved":
                self.saved(document.path, document.file_text())
                return
            label = change.label if kind == "edit" else f"{kind} {change.label}"
            try:
                self.record_text(document.file_text(), label)
            except JournalError as exc:
                if on_problem is not None:
                    on_problem(str(exc))

        return document.subscribe(listen)


# --- recovery ----------------------------------------------------------------------------------


@dataclass
class Recovery:
    """Unsaved work a crashed session left in a journal."""

    journal_path: Path
    program_path: Path | None
    text: str  # the program's file text after the last journaled change
    edits: int
    label: str  # the last change
    time: float
    host: str
    base_changed: bool  # the file on disk is no longer what those edits started from
    pointer: Path | None = None
    kind: DocumentKind = PROGRAM

    def load(self, profile: ArmProfile) -> Program:
        """The recovered program; ProgramFileError (naming the journal) if it no longer fits."""
        return loads_program(self.text, profile, self.journal_path)

    def check(self, profile: ArmProfile) -> object:
        """The recovered document (a ``Program`` or a ``DHChain``), checked like a file of its
        kind; its ``FileFormatError`` names the journal if it no longer fits."""
        return self.kind.check(self.text, self.journal_path, profile)

    def stamp_now(self) -> FileStamp | None:
        """The document's file as it is now (None: no file), to restore only over that."""
        return FileStamp.of(self.program_path) if self.program_path is not None else None

    def discard(self) -> None:
        for p in (self.journal_path, self.pointer):
            if p is not None:
                p.unlink(missing_ok=True)

    def summary(self) -> str:
        noun = self.kind.noun
        if self.program_path is None:
            what = f"an untitled {noun}"
        elif self.kind is PROGRAM:
            what = self.program_path.name
        else:
            what = f"the {noun} {self.program_path.name}"
        when = time.strftime("%Y-%m-%d %H:%M", time.localtime(self.time))
        s = "s" if self.edits != 1 else ""
        text = f"{self.edits} unsaved edit{s} to {what} from {when} (last: {self.label})"
        if self.base_changed:
            text += "; the file has changed on disk since"
        return text


def _read(path: Path, pointer: Path | None = None) -> tuple[Recovery | None, bool]:
    """(recovery or None, live). Holding the lock while reading keeps a finder in another
    process from pruning the same journal at the same time."""
    try:  # O_NONBLOCK: a FIFO named like a journal must not block recovery
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return None, False
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None, True  # not a journal we wrote: skip it, and leave it where it is
        if not _lock(fd):
            return None, True
        data = b""
        while chunk := os.read(fd, 1 << 16):
            data += chunk
    finally:
        os.close(fd)
    header, last = None, None
    for raw in data.split(b"\n"):  # the last element is "" or a torn line
        try:
            obj = json.loads(raw)
        except (ValueError, RecursionError):  # a torn line, or hostile nesting
            continue
        if not isinstance(obj, dict):
            continue
        if obj.get("journal") == JOURNAL_MAGIC:
            header = obj
        elif header is not None and isinstance(obj.get("text", obj.get("program")), str):
            last = obj  # "program": what version 1 journals before D-H tables called the text
    if header is None or last is None:
        return None, False
    kind_name = header.get("kind", PROGRAM.name)
    kind = KINDS.get(kind_name) if isinstance(kind_name, str) else None
    if kind is None:  # a newer tm-tui's kind: leave it for that version
        return None, True
    prog = header.get("program_path")
    program_path = Path(prog) if isinstance(prog, str) and prog else None
    current = _file_sha(program_path)
    base = header.get("base_sha256")
    rec = Recovery(
        journal_path=path,
        program_path=program_path,
        text=last.get("text", last.get("program")),
        edits=_count(last.get("n")),
        label=_text(last.get("label")),
        time=_when(last.get("time")),
        host=_text(header.get("host")),
        base_changed=program_path is not None and current != base,
        pointer=pointer,
        kind=kind,
    )
    if program_path is not None and current is not None:
        try:
            if read_text_file(program_path, ProgramFileError) == rec.text:
                return None, False  # the file already holds exactly this: nothing to recover
        except ProgramFileError:
            pass
    return rec, False


def _count(value: object) -> int:
    """A record's edit count; a damaged one must not cost the work it records."""
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else 1


def _text(value: object) -> str:
    return value if isinstance(value, str) else ""


def _when(value: object) -> float:
    """A record's time (seconds since 1970); a damaged one reads as unknown (0)."""
    ok = isinstance(value, int | float) and not isinstance(value, bool)
    return float(value) if ok and 0 <= value < 1e11 else 0.0


def _gather(candidates: list[tuple[Path, Path | None]]) -> list[Recovery]:
    found = []
    seen = set()
    for path, pointer in candidates:
        key = path.resolve()
        if key in seen:
            continue
        seen.add(key)
        rec, live = _read(path, pointer)
        if rec is not None:
            found.append(rec)
        elif not live:
            # nothing to recover in it (no edits, or already saved): tidy it away
            for p in (path, pointer):
                if p is not None:
                    try:
                        p.unlink()
                    except OSError:
                        pass
    found.sort(key=lambda r: r.time, reverse=True)
    return found


def _pointed(folder: Path) -> list[tuple[Path, Path | None]]:
    out = []
    for pointer in folder.glob(f"*{POINTER_SUFFIX}"):
        try:
            target = Path(read_text_file(pointer, ProgramFileError).strip())
        except ProgramFileError:
            continue
        if target.exists():
            out.append((target, pointer))
        else:
            try:
                pointer.unlink()  # its journal was saved away or discarded
            except OSError:
                pass
    return out


def find_recoverable(
    program_path: Path | str, *, state_folder: Path | str | None = None
) -> list[Recovery]:
    """Unsaved work crashed sessions left for this program file, newest first.

    Journals of running sessions are skipped; journals with nothing to recover are removed.
    """
    path = Path(program_path).resolve()
    folder = Path(state_folder) if state_folder else state_dir()
    beside = re.compile(rf"^\.{re.escape(path.name)}\.{_SESSION}{re.escape(JOURNAL_SUFFIX)}$")
    candidates: list[tuple[Path, Path | None]] = []
    if path.parent.is_dir():
        candidates += [(p, None) for p in path.parent.iterdir() if beside.match(p.name)]
    pointers = {t.resolve(): ptr for t, ptr in _pointed(folder)} if folder.is_dir() else {}
    candidates = [(p, pointers.get(p.resolve())) for p, _ in candidates]
    if folder.is_dir():
        digest = hashlib.sha1(str(path).encode()).hexdigest()[:10]
        mine = re.compile(
            rf"^{re.escape(path.stem)}-{digest}\.{_SESSION}{re.escape(JOURNAL_SUFFIX)}$"
        )
        candidates += [(p, None) for p in folder.iterdir() if mine.match(p.name)]
    return _gather(candidates)


def find_all_recoverable(*, state_folder: Path | str | None = None) -> list[Recovery]:
    """Every piece of unsaved work this user's crashed sessions left, newest first."""
    folder = Path(state_folder) if state_folder else state_dir()
    if not folder.is_dir():
        return []
    candidates = [(p, None) for p in folder.glob(f"*{JOURNAL_SUFFIX}")]
    candidates += _pointed(folder)
    return _gather(candidates)


def recover_into(
    recovery: Recovery, profile: ArmProfile, journal: Journal | None = None
) -> ProgramEditor:
    """An editor holding the recovered work as one undoable, unsaved change.

    Undo returns to the file as it is on disk. With ``journal``, the new session's journal
    records the recovered state before the old journal is removed, so a second crash loses
    nothing; without one the old journal stays until ``recovery.discard()``.
    """
    program = recovery.load(profile)
    path = recovery.program_path
    editor = None
    if path is not None and path.exists():
        try:
            editor = ProgramEditor.open(path, profile)
        except ProgramFileError:
            editor = None  # the file itself went bad: start from the recovered state alone
    if editor is None:
        editor = ProgramEditor(program, profile, path)
        if path is not None:  # a save asks before it replaces a file that went bad meanwhile
            editor.stamp = FileStamp.of(path)
        editor.mark_unsaved()
        if journal is not None:
            journal.attach(editor)
            journal.record(program, "recover unsaved work")
    else:
        if journal is not None:
            journal.attach(editor)
        editor.replace_program(program, "recover unsaved work")
    if journal is not None:  # the work is safe in the new journal now
        recovery.discard()
    return editor
