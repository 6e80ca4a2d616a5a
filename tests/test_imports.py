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
