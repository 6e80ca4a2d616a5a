"""The key tables: one ``Binding`` a line in each pane's ``bindings.py``, every key F1 lists
named by an id, and the Command pane's axis keys the ones its rows show."""

import inspect

import pytest

from tm_tui.ui import bindings as app_bindings
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.command import bindings as command_bindings
from tm_tui.ui.command.pane import CommandPane
from tm_tui.ui.command.panels import AXIS_KEYS
from tm_tui.ui.dh import bindings as dh_bindings
from tm_tui.ui.dh.pane import DHAssistPane
from tm_tui.ui.serial import bindings as serial_bindings
from tm_tui.ui.serial.pane import SerialPane
from tm_tui.ui.waypoints import bindings as waypoints_bindings
from tm_tui.ui.waypoints.pane import WaypointsPane

TABLES = [
    (TmTuiApp, app_bindings),
    (CommandPane, command_bindings),
    (DHAssistPane, dh_bindings),
    (WaypointsPane, waypoints_bindings),
    (SerialPane, serial_bindings),
]


@pytest.mark.parametrize("owner, module", TABLES, ids=lambda x: getattr(x, "__name__", ""))
def test_each_binding_is_one_line_of_its_table_with_an_id(owner, module):
    rows = [ln for ln in inspect.getsource(module).splitlines() if "Binding(" in ln]
    rows = [ln for ln in rows if "Binding.Group(" not in ln]
    assert len(rows) == len(owner.BINDINGS)  # one line each, none built in a loop
    assert all(ln.rstrip().endswith("),") for ln in rows)
    ids = [b.id for b in owner.BINDINGS]
    assert None not in ids and len(set(ids)) == len(ids)


def test_the_axis_keys_are_the_ones_the_command_rows_show():
    by_id = {b.id: b.key for b in CommandPane.BINDINGS}
    for axis, key in AXIS_KEYS.items():
        assert by_id[f"command.{axis}-plus"] == key
        assert by_id[f"command.{axis}-minus"] == key.upper()
