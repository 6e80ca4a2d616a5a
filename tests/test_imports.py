"""Import hygiene: the core stays free of the UI and the serial port."""

import subprocess
import sys


def modules_after(statement):
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_core_imports_neither_textual_nor_serial():
    mods = modules_after("import tm_tui.core, tm_tui.core.teachmover, tm_tui.core.dhfile")
    assert not {m for m in mods if m.split(".")[0] in {"textual", "serial", "rich", "plotext"}}


def test_cli_parser_is_light():
    mods = modules_after("import tm_tui.cli as c; c.build_parser()")
    assert not {m for m in mods if m.split(".")[0] in {"textual", "serial", "numpy", "plotext"}}


def test_app_module_leaves_plotting_and_the_serial_port_for_later():
    # the first frame needs neither: plotext loads when a chart is first drawn, pyserial when a
    # port opens (after the first frame); both cost start-up time on a slow classroom PC
    mods = modules_after("import tm_tui.ui.app")
    assert "textual" in mods  # the app really was imported
    assert not {m for m in mods if m.split(".")[0] in {"plotext", "serial"}}


# the panes hidden at start, and what only they (or a later moment) need
HIDDEN_PANE_PACKAGES = ("tm_tui.ui.dh", "tm_tui.ui.waypoints", "tm_tui.ui.serial")
AFTER_THE_FIRST_FRAME = (
    "tm_tui.protocol",  # the serial link opens after the first frame
    "tm_tui.emulator",  # so does the virtual arm
    "tm_tui.core.safety",  # checks a move: none is made before the first frame
    "tm_tui.core.journal",  # recovery is offered by the Waypoints pane, once it mounts
    "tm_tui.ui.widgets.dialogs",  # dialogs open on a key
)


def test_the_app_leaves_the_hidden_panes_for_after_the_first_frame():
    # the D-H, Waypoints and Serial panes are made when their slot mounts, just after the
    # first frame: importing them before it made a student on a slow PC wait for panes
    # they cannot see yet
    mods = modules_after("import tm_tui.ui.app as a; a.TmTuiApp(connect=False)")
    assert "tm_tui.ui.command.pane" in mods  # the pane shown first is there
    early = {m for m in mods if m.startswith(HIDDEN_PANE_PACKAGES + AFTER_THE_FIRST_FRAME)}
    assert early == set()
