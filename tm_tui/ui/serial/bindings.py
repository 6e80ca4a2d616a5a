"""The Serial pane's keys, one line each.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# fmt: off
SERIAL_BINDINGS = [
    Binding("ctrl+o", "pick_port", "port", id="serial.pick-port", tooltip="choose the port, baud and framing; connect"),
    Binding("ctrl+r", "toggle_connection", "connect", id="serial.toggle-connection", tooltip="disconnect, or connect again"),
    Binding("ctrl+t", "cycle_view", "view", id="serial.cycle-view", tooltip="log view: decoded, raw or hex"),
    Binding("ctrl+f", "find", "find", id="serial.find", tooltip="find in the log (Enter or Up: older, Down: newer)"),
    Binding("ctrl+l", "toggle_log_file", "log file", id="serial.toggle-log-file", tooltip="start or stop logging to a file"),
    Binding("ctrl+n", "choose_arm", "arm", show=False, id="serial.choose-arm", tooltip="which arm on a daisy chain to talk to"),
    Binding("up", "up_down(-1)", "history", show=False, id="serial.up-down-back", tooltip="the previous line sent (find: older match)"),
    Binding("down", "up_down(1)", "history", show=False, id="serial.up-down-on", tooltip="the next line sent (find: newer match)"),
    Binding("tab", "complete", "complete", show=False, id="serial.complete", tooltip="complete the command word (@RE: @READ @RESET)"),
    Binding("pageup", "page(-1)", "page up", show=False, id="serial.page-back", tooltip="scroll the log back a page"),
    Binding("pagedown", "page(1)", "page down", show=False, id="serial.page-on", tooltip="scroll the log on a page (at the end: follow)"),
    Binding("enter", "send", "send", show=False, id="serial.send", tooltip="send the command line (moves are checked first)"),
]
# fmt: on
