"""Layering: the protocol and the emulator never import Textual; the emulator (started in-process
by the app) needs no pyserial, and importing the protocol defers pyserial until a port opens."""

import subprocess
import sys


def modules_after(statement):
    code = f"import sys; {statement}; print('\\n'.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return {m.split(".")[0] for m in out.stdout.split()}


def test_emulator_imports_neither_textual_nor_serial_nor_numpy():
    mods = modules_after("import tm_tui.emulator; tm_tui.emulator.start_virtual_arm().close()")
    assert not mods & {"textual", "serial", "numpy", "rich"}


def test_protocol_imports_serial_only_when_a_port_opens():
    mods = modules_after("import tm_tui.protocol.operations, tm_tui.protocol.link")
    assert "textual" not in mods and "serial" not in mods
