"""Bad arguments to any command end in exit code 2, that command's usage line and a message:
never a Python traceback, never a silent default. Run as a user runs them (a fresh interpreter).

The table lists every subcommand, from ``tm_tui.cli.command_modules()``: a new command fails
``test_every_command_has_bad_argument_cases`` until its cases are added here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.cli_helpers import tm
from tm_tui.cli import build_parser, command_modules, global_options

ROOT = Path(__file__).parents[1]
PICK = str(ROOT / "programs" / "waypoints" / "pick_and_place.toml")
DH = str(ROOT / "programs" / "dh" / "teachmover.toml")
PROFILE = str(ROOT / "programs" / "profiles" / "teachmover.toml")
Q = "0,0,0,0,0"

BAD = {
    "fk": [
        ("--q", "inf,0,0,0,0"),
        ("--q", "1e400,0,0,0,0"),
        ("--q", "nan,0,0,0,0"),
        ("--q", "-inf,0,0,0,0"),
        ("--q", "1e300,0,0,0,0"),
        ("--q", ""),
        ("--q", "0,,0,0,0"),
        ("--q", "0,zero,0,0,0"),
        ("--q", "0,0,0"),
        ("--dh", "", "--q", Q),
        ("--dh", DH, "--profile", PROFILE, "--q", Q),  # one of them would be ignored
    ],
    "ik": [
        ("--xyz", "300,0,inf"),
        ("--xyz", "300,0"),
        ("--xyz", "300,0,150", "--pitch", "nan"),
        ("--xyz", "300,0,150", "--roll", "1e400"),
        ("--xyz", "300,0,150", "--near", "0,0,0"),
    ],
    "dh": [
        ("planar2r", "--q", "-30,nan"),
        ("planar2r", "--q", "1,2,3"),
        ("",),
        ("nope",),
        ("planar2r", "--json", "--text"),
    ],
    "check": [("",), ("nope.toml",), (PICK, "--profile", "")],
    "compile": [(PICK, "--run"), (PICK, "--eol", "lflf"), ("",)],
    "send": [
        (PICK,),
        (PICK, "--port", ""),
        (PICK, "--port", "x", "--baud", "0"),
        (PICK, "--port", "x", "--baud", "-9600"),
        (PICK, "--port", "x", "--baud", "99999999999999999999"),
        (PICK, "--port", "x", "--baud", "9600.5"),
        (PICK, "--port", "x", "--baud", "19200"),  # not a rate of the TeachMover's switch
        (PICK, "--port", "x", "--run"),
    ],
    "recover": [("--restore", "x"), ("--restore", "1", "--discard", "1"), ("--to", "x")],
    "emulate": [
        ("--object-width", "-5"),
        ("--object-width", "nan"),
        ("--object-width", "0"),
        ("--speedup", "inf"),
        ("--speedup", "0"),
        ("--tcp", "70000"),
        ("--baud", "0"),
        ("--baud", "19200"),
        ("--link", ""),
        ("--control", ""),
    ],
    "bench": [("--only", "nonsense")],
    "guard": [
        ("--listen", "4000"),  # no --port: which arm?
        ("--port", "x"),  # serves nothing
        ("--port", "x", "--listen", "70000"),
        ("--port", "x", "--listen", "lab-pc:4000"),  # a name, not an address of this machine
        ("--port", "x", "--listen-raw", "four"),
        ("--port", "x", "--listen", "0.0.0.0:4000"),  # beyond this machine without --allow
        ("--port", "x", "--listen", "4000", "--allow", "10.1.2.0/33"),
        ("--port", "x", "--listen", "4000", "--allow", "lab"),
        ("--port", "x", "--listen", "4000", "--idle-release", "0"),
        ("--port", "x", "--listen", "4000", "--idle-release", "nan"),
        ("--port", "x", "--listen", "4000", "--log", ""),
        ("--port", "x", "--listen", "4000", "--log-keep", "0"),
        ("--port", "x", "--group", "lab"),  # --group without --link
        ("--port", "x", "--link", "l", "--group", "no-such-group-here"),
    ],
}

# What each command needs to run, so that only the option under test can make it fail.
GOOD = {
    "fk": ("--q", Q),
    "ik": ("--xyz", "300,0,150"),
    "dh": ("planar2r",),
    "check": (PICK,),
    "compile": (PICK,),
    "send": (PICK, "--port", "/dev/no-such-arm"),
    "recover": ("--restore", "1", "--discard", "1"),  # refused after parsing: nothing touched
    "emulate": ("--tcp", "0", "--link", "x"),  # refused after parsing: no virtual arm starts
    "bench": ("--only", "nonsense"),
    "guard": ("--port", "x", "--listen", "0.0.0.0:1"),  # refused after parsing: no --allow
}

# A value of each global option good enough to parse, and a bad one.
GLOBAL_VALUES = {"profile": PROFILE, "port": "/dev/no-such-arm", "baud": "2400"}
BAD_GLOBAL_VALUES = {"profile": "", "port": "", "baud": "0"}


def names() -> list[str]:
    return [m.__name__.rsplit(".", 1)[-1] for m in command_modules()]


def usage_error(*args: str) -> str:
    """Run tm-tui ARGS: exit 2, a usage line, no traceback. Returns stderr."""
    proc = tm(*args, ok=(2,))
    assert "Traceback" not in proc.stderr + proc.stdout, proc.stderr
    assert proc.stderr.startswith("usage: tm-tui"), proc.stderr
    assert "error: " in proc.stderr.splitlines()[-1], proc.stderr
    return proc.stderr


def test_every_command_has_bad_argument_cases():
    assert sorted(BAD) == sorted(names()) and sorted(GOOD) == sorted(names())


CASES = [(name, args) for name in BAD for args in BAD[name]]


@pytest.mark.parametrize(("name", "args"), CASES, ids=[f"{n} {' '.join(a)}" for n, a in CASES])
def test_bad_arguments_exit_2_with_the_commands_usage_line(name, args):
    assert f"usage: tm-tui {name}" in usage_error(name, *args)


@pytest.mark.parametrize("name", names())
def test_an_unknown_option_exits_2_with_the_commands_usage_line(name):
    assert f"usage: tm-tui {name}" in usage_error(name, *GOOD[name], "--no-such-option")


def global_option_cases(taken: bool) -> list[tuple[str, str, str]]:
    parser = build_parser()
    modules = {m.__name__.rsplit(".", 1)[-1]: m for m in command_modules()}
    out = []
    for name, module in modules.items():
        for action in global_options(parser):
            if (action.dest in module.GLOBAL_OPTIONS) == taken:
                out.append((name, action.dest, max(action.option_strings, key=len)))
    return out


@pytest.mark.parametrize(("name", "dest", "option"), global_option_cases(taken=False))
def test_a_global_option_a_command_does_not_use_is_refused_before_and_after_it(name, dest, option):
    value = () if dest not in GLOBAL_VALUES else (GLOBAL_VALUES[dest],)
    before = usage_error(option, *value, name, *GOOD[name])
    assert f"{name} does not use {option}" in before and "the app" in before
    after = usage_error(name, *GOOD[name], option, *value)
    assert f"{name} does not use {option}" in after


@pytest.mark.parametrize(("name", "dest", "option"), global_option_cases(taken=True))
def test_a_bad_global_value_is_refused_before_and_after_the_command(name, dest, option):
    bad = BAD_GLOBAL_VALUES[dest]
    assert f"argument {option}" in usage_error(option, bad, name, *GOOD[name])
    assert f"argument {option}" in usage_error(name, *GOOD[name], option, bad)


@pytest.mark.parametrize(
    "args",
    [("--baud", "-5"), ("--baud", "0"), ("--baud", "19200"), ("--port", ""), ("--profile", "")],
)
def test_the_apps_own_bad_options_exit_2_before_it_starts(args):
    usage_error(*args)


# --- negative numbers in lists -----------------------------------------------------------------


def test_negative_number_lists_work_as_written():
    fk = json.loads(tm("fk", "--q", "-30,10,-20,5,0", "--json").stdout)
    assert fk["q"] == [-30, 10, -20, 5, 0]
    assert fk == json.loads(tm("fk", "--q=-30,10,-20,5,0", "--json").stdout)
    ik = json.loads(tm("ik", "--xyz", "-100,200,150", "--json", ok=(3,)).stdout)
    assert ik["target"]["xyz_mm"] == [-100, 200, 150] and ik["reason"]
    ik = json.loads(tm("ik", "--xyz", "300,-100,150", "--pitch", "-4.5e1", "--json").stdout)
    assert ik["target"] == {"xyz_mm": [300, -100, 150], "pitch_deg": -45, "roll_deg": 0}
    near = json.loads(
        tm("ik", "--xyz", "300,-100,150", "--near", "-20,10,-30,0,0", "--json").stdout
    )
    assert near["reachable"]
    dh = json.loads(tm("dh", "planar2r", "--q", "-30,45", "--json").stdout)
    assert dh["q"] == [-30, 45] and dh["params"][0][1] == pytest.approx(-30)


# --- fixed-point numbers --------------------------------------------------------------------------


def test_no_minus_zero_in_printed_numbers():
    # at home the tip's y and several matrix cells are -1e-17 or so: printed, that is 0.000
    assert "-0.000" not in tm("fk", "--q", Q).stdout
    assert "-0.000" not in tm("ik", "--xyz", "452.1,0,195").stdout
    assert "-0.000" not in tm("dh", "teachmover", "--q", Q).stdout
