"""Property-based fuzzing of every file reader: hostile input ends in the reader's typed error
naming the file, or in a model that really is valid; never another exception, never a hang.

Readers: waypoint programs, D-H tables, arm profiles (``core/tomlio.read_toml`` under each) and
the edit journal (``core/journal``). tm-tui writes ``.tmc`` and CSV exports but never reads
them, so they have no reader to fuzz. Inputs: random bytes, truncations and byte flips of the
shipped examples, their parsed values replaced by hostile ones (NaN, infinities, huge, tiny and
negative numbers, wrong types, nested lists), deep nesting, and damaged journals.

Each case is bounded: files are small (hypothesis sizes), and ``hang_guard`` turns a case that
runs for seconds into a failure instead of a stuck suite. ``FUZZ_CASES`` sets the examples per
test (default 500, three times that for hostile values: 5,000 cases in about 30 s on a loaded
2-core machine; ``--hypothesis-show-statistics`` counts them and how many load or are refused).
"""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import tempfile
import tomllib
from contextlib import contextmanager
from dataclasses import fields, is_dataclass
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from tm_tui.core import arm as arm_module
from tm_tui.core.arm import ArmProfile, default_profile, load_profile, most_move_samples
from tm_tui.core.dhfile import load_dh
from tm_tui.core.errors import (
    DHFileError,
    FileFormatError,
    ProfileError,
    ProgramFileError,
    TmTuiError,
)
from tm_tui.core.journal import JOURNAL_MAGIC, JOURNAL_SUFFIX, find_all_recoverable
from tm_tui.core.program import load_program
from tm_tui.core.safety import check_pose, check_segment
from tm_tui.core.steps import steps_from_joints
from tm_tui.core.teachmover import TeachMover

ROOT = Path(__file__).parents[2]
PROGRAMS = sorted((ROOT / "programs" / "waypoints").glob("*.toml"))
TABLES = sorted((ROOT / "programs" / "dh").glob("*.toml"))
PROFILES = sorted((ROOT / "programs" / "profiles").glob("*.toml"))
PROFILE = default_profile()
CASES = int(os.environ.get("FUZZ_CASES", "500"))
HANG_S = 10  # a case is a few ms; only a hang gets near this

FUZZ = settings(
    max_examples=CASES,
    deadline=None,  # timing varies under load; hang_guard bounds each case instead
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,
)


class Hang(Exception):
    pass


@contextmanager
def hang_guard(seconds: float = HANG_S):
    def expired(signum, frame):
        raise Hang(f"a reader ran for {seconds} s on one small file")

    old = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


_WORK = Path(tempfile.mkdtemp(prefix="tm-tui-fuzz-"))


@pytest.fixture(scope="module", autouse=True)
def _remove_work_folder():
    yield
    shutil.rmtree(_WORK, ignore_errors=True)


def put(data: bytes | str, name: str = "case.toml") -> Path:
    path = _WORK / name
    if isinstance(data, str):
        data = data.encode("utf-8", "surrogatepass")
    path.write_bytes(data)
    return path


# --- what a loaded model must satisfy --------------------------------------------------------


def numbers(obj) -> list[float]:
    """Every number in a (nested) dataclass."""
    out = []
    for f in fields(obj):
        value = getattr(obj, f.name)
        if is_dataclass(value):
            out += numbers(value)
        elif isinstance(value, tuple):
            for item in value:
                out += numbers(item) if is_dataclass(item) else []
        elif isinstance(value, int | float) and not isinstance(value, bool):
            out.append(value)
    return out


def assert_valid_profile(p: ArmProfile) -> None:
    assert all(math.isfinite(v) for v in numbers(p))
    g, c = p.geometry, p.collision
    for v in (g.base_height_mm, g.upper_arm_mm, g.forearm_mm, g.wrist_to_tip_mm):
        assert 0 < v < arm_module.MAX_LENGTH_MM
    for j in p.joints:
        assert -720 <= j.min_deg < j.max_deg <= 720 and j.steps_per_deg > 0
    assert 0 <= p.grip.min_mm < p.grip.max_mm and p.grip.steps_per_inch > 0
    assert p.speed.tick_us > 0 and 1 <= p.program_steps <= 255
    # any rate a port can run at (the arm's own switch is 110..9600: core/baud.py)
    low_baud, high_baud = arm_module.PROFILE_BAUD_RANGE
    assert low_baud <= p.serial.baud <= high_baud
    assert arm_module.is_command_symbol(p.serial.command_symbol)
    assert 0.1 <= c.path_step_mm <= 50 and c.table_margin_mm >= 0
    assert most_move_samples(p) <= arm_module.MAX_MOVE_SAMPLES
    # and the kinematics and safety checks work on it (typed results, finite numbers)
    arm = TeachMover(p)
    assert np.isfinite(arm.fkine(p.home_deg)).all()
    check_pose(p, p.home_deg, p.grip.min_mm)
    mid = [(j.min_deg + j.max_deg) / 2 for j in p.joints]
    check_segment(p, p.home_deg, p.grip.min_mm, mid, p.grip.max_mm, from_actual=True)
    x, y, z = arm.tip(mid)
    try:
        arm.ik(x, y, z, -math.pi / 2, 0.0)
    except TmTuiError:  # unreachable or out of range is a typed answer
        pass
    try:
        steps_from_joints(p, mid, p.grip.max_mm)
    except TmTuiError:  # a geared-down joint may need counts beyond 16 bits: a typed answer
        pass


def assert_valid_program(prog) -> None:
    assert prog.waypoints
    for wp in prog.waypoints:
        assert all(math.isfinite(q) for q in wp.q_deg) and math.isfinite(wp.grip_mm)
        for q, (lo, hi) in zip(wp.q_deg, PROFILE.limits_deg, strict=True):
            assert lo - 1e-6 <= q <= hi + 1e-6
        assert PROFILE.grip.min_mm <= wp.grip_mm <= PROFILE.grip.max_mm


def assert_valid_chain(chain) -> None:
    assert 1 <= chain.n <= 32
    T = chain.fkine(np.zeros(chain.n))
    assert np.isfinite(T).all()


READERS = {
    "program": (lambda p: load_program(p, PROFILE), ProgramFileError, assert_valid_program),
    "dh": (load_dh, DHFileError, assert_valid_chain),
    "profile": (load_profile, ProfileError, assert_valid_profile),
}
EXAMPLES = {"program": PROGRAMS, "dh": TABLES, "profile": PROFILES}


def read_or_refuse(kind: str, path: Path) -> None:
    """The property: the reader's typed error naming the file, or a valid model."""
    load, error, assert_valid = READERS[kind]
    with hang_guard():
        try:
            model = load(path)
        except error as exc:
            assert str(path) in str(exc) and exc.why
            assert len(str(exc)) < 2000  # one readable line, however big the bad value
            event(f"{kind}: refused")
            return
        except FileFormatError as exc:  # pragma: no cover - the wrong typed error
            pytest.fail(f"{kind} reader raised {type(exc).__name__}: {exc}")
        assert_valid(model)
        event(f"{kind}: loaded")  # --hypothesis-show-statistics shows how often each happens


# --- strategies ----------------------------------------------------------------------------------

HOSTILE_NUMBERS = st.sampled_from(
    [
        math.nan,
        math.inf,
        -math.inf,
        1e308,
        -1e308,
        1e-300,
        -1e-300,
        0.0,
        -0.0,
        -1.0,
        1e12,
        2**63 - 1,
        -(2**63),
        0,
        -1,
        256,
        10**6,
        10**400,  # TOML integers have no size limit; float() of this overflows
        -(10**400),
    ]
)
NESTED = st.recursive(st.integers(), lambda inner: st.lists(inner, max_size=2), max_leaves=40)
HOSTILE_VALUES = st.one_of(
    HOSTILE_NUMBERS,
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["", "\x00", "5", ",", " ", "\r", "é", "inf", "@@"]),
    st.lists(st.floats(allow_nan=True), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    NESTED,
)


def leaves(data, prefix=()):
    """Paths to every value in parsed TOML (tables and lists walked)."""
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in items:
        path = (*prefix, key)
        yield path
        if isinstance(value, dict | list):
            yield from leaves(value, path)


@st.composite
def mutated_text(draw, kind: str) -> str:
    """An example file with one to three of its values replaced, removed or added to."""
    source = draw(st.sampled_from(EXAMPLES[kind]))
    data = tomllib.loads(source.read_text())
    for _ in range(draw(st.integers(1, 3))):
        paths = list(leaves(data))
        path = draw(st.sampled_from(paths))
        *parents, last = path
        holder = data
        for key in parents:
            holder = holder[key]
        action = draw(st.sampled_from(["replace", "replace", "replace", "delete", "add"]))
        if action == "replace":
            holder[last] = draw(HOSTILE_VALUES)
        elif action == "delete":
            del holder[last]
        elif isinstance(holder, dict):
            holder[draw(st.sampled_from(["extra", "min_deg", "q_min_deg", "speed"]))] = draw(
                HOSTILE_VALUES
            )
    try:
        return tomli_w.dumps(data)
    except (TypeError, ValueError):  # tomli_w cannot write some shapes (a list of mixed tables)
        return source.read_text()


@st.composite
def damaged_bytes(draw, kind: str) -> bytes:
    """An example file truncated and with bytes flipped, inserted or deleted."""
    data = bytearray(draw(st.sampled_from(EXAMPLES[kind])).read_bytes())
    data = data[: draw(st.integers(0, len(data)))]
    for _ in range(draw(st.integers(0, 4))):
        if not data:
            break
        i = draw(st.integers(0, len(data) - 1))
        op = draw(st.sampled_from(["flip", "insert", "delete"]))
        byte = draw(st.sampled_from([0x00, 0xFF, 0x5B, 0x22, 0x3D, 0x0A, 0x2D, 0x39, 0xC3]))
        if op == "flip":
            data[i] = byte
        elif op == "insert":
            data.insert(i, byte)
        else:
            del data[i]
    return bytes(data)


def deep(open_: str, depth: int, key: str) -> str:
    return f"{key} = " + open_ * depth + "\n"


KINDS = st.sampled_from(sorted(READERS))


# --- the properties ------------------------------------------------------------------------------


@FUZZ
@given(kind=KINDS, data=st.binary(max_size=600))
def test_random_bytes(kind, data):
    read_or_refuse(kind, put(data))


@FUZZ
@given(data=st.data(), kind=KINDS)
def test_truncated_and_damaged_examples(data, kind):
    read_or_refuse(kind, put(data.draw(damaged_bytes(kind))))


@settings(FUZZ, max_examples=CASES * 3)
@given(data=st.data(), kind=KINDS)
def test_examples_with_hostile_values(data, kind):
    read_or_refuse(kind, put(data.draw(mutated_text(kind))))


@FUZZ
@given(
    kind=KINDS,
    opener=st.sampled_from(["[", "{a = ", "[{a = ", "[[", "{"]),
    depth=st.sampled_from([30, 33, 200, 999, 1000, 5000, 100_000]),
    key=st.sampled_from(["format", "name", "link", "waypoint", "geometry"]),
)
def test_deep_nesting(kind, opener, depth, key):
    read_or_refuse(kind, put(deep(opener, depth, key)))


@FUZZ
@given(kind=KINDS, digits=st.integers(4000, 20000), sign=st.sampled_from(["", "-"]))
def test_numbers_too_long_to_convert(kind, digits, sign):
    text = (EXAMPLES[kind][0]).read_text() + f"\nhuge = {sign}{'9' * digits}\n"
    read_or_refuse(kind, put(text))


# --- the journal -----------------------------------------------------------------------------


SPECIAL_PATHS = st.sampled_from(
    [
        "/dev/zero",
        "/dev/urandom",
        "/dev/null",
        "/dev/tty",
        "/proc/self/mem",
        "/proc/kmsg",
        "/",
        "",
        ".",
        "..",
        "\x00",
        "a\x00b.toml",
        "/etc/shadow",
        "x" * 300,
        "/proc/self/fd/0",
    ]
)


JSON_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=10),
        st.sampled_from(["/dev/zero", "/dev/urandom", str(_WORK), str(_WORK / "pipe"), "\x00"]),
    ),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner),
    max_leaves=10,
)


@st.composite
def journal_bytes(draw) -> bytes:
    """A journal: a header and records with hostile fields, truncated or damaged."""
    header = {"journal": JOURNAL_MAGIC, "version": 1}
    for key in ("program_path", "base_sha256", "host", "session"):
        if draw(st.booleans()):
            header[key] = draw(JSON_VALUES)
    if draw(st.booleans()):  # a program path the finder reads: a device, a FIFO, a NUL
        header["program_path"] = draw(SPECIAL_PATHS | st.just(str(_WORK / "pipe")))
    lines = [header]
    for _ in range(draw(st.integers(0, 3))):
        record = {"program": draw(st.one_of(mutated_text("program"), st.text(max_size=50)))}
        for key in ("n", "time", "label"):
            if draw(st.booleans()):
                record[key] = draw(JSON_VALUES)
        lines.append(record)
    data = b"".join(json.dumps(obj).encode() + b"\n" for obj in lines)
    if draw(st.booleans()):
        data = data[: draw(st.integers(0, len(data)))]
    if draw(st.booleans()):
        data += b"[" * draw(st.sampled_from([10, 5000, 100_000])) + b"\n"
    return data


@pytest.fixture(scope="module")
def journal_folder():
    folder = _WORK / "state"
    folder.mkdir(exist_ok=True)
    pipe = _WORK / "pipe"
    if not pipe.exists():
        os.mkfifo(pipe)
    return folder


@FUZZ
@given(data=journal_bytes(), as_fifo=st.booleans())
def test_damaged_journals(journal_folder, data, as_fifo):
    for old in journal_folder.iterdir():
        old.unlink()
    path = journal_folder / f"untitled.123-abc{JOURNAL_SUFFIX}"
    if as_fifo:
        os.mkfifo(path)  # a FIFO named like a journal
    else:
        path.write_bytes(data)
    with hang_guard():
        found = find_all_recoverable(state_folder=journal_folder)
        for rec in found:
            assert isinstance(rec.summary(), str)
            try:
                rec.load(PROFILE)
            except ProgramFileError as exc:
                assert str(rec.journal_path) in str(exc)


@st.composite
def profile_with_odd_numbers(draw) -> str:
    """The TeachMover profile with numbers redrawn anywhere near plausible: many load, and a
    loaded one must then work in the kinematics and the safety checks."""
    data = tomllib.loads(PROFILES[0].read_text())
    paths = [
        p
        for p in leaves(data)
        if isinstance(_at(data, p), int | float)
        and not isinstance(_at(data, p), bool)
        and p != ("version",)
    ]
    for path in draw(st.lists(st.sampled_from(paths), min_size=1, max_size=4, unique=True)):
        *parents, last = path
        old = _at(data, path)
        if isinstance(old, int):
            value = draw(st.integers(-10, 10_000))
        else:
            value = draw(st.floats(-1.0, 1.0) | st.floats(-2000.0, 2000.0) | st.floats(1e-6, 1e5))
        _at(data, tuple(parents))[last] = value
    return tomli_w.dumps(data)


def _at(data, path):
    for key in path:
        data = data[key]
    return data


@FUZZ
@given(text=profile_with_odd_numbers())
def test_profiles_with_odd_numbers(text):
    read_or_refuse("profile", put(text))


@FUZZ
@given(kind=KINDS, name=st.one_of(SPECIAL_PATHS, st.text(max_size=40)))
def test_any_file_name(kind, name):
    # a typed file name can be anything; the reader must refuse it or load what is there
    path = _WORK / name if name and not name.startswith("/") else Path(name)
    load, error, assert_valid = READERS[kind]
    with hang_guard():
        try:
            assert_valid(load(path))
        except error as exc:
            assert exc.why and "\x00" not in str(exc)
