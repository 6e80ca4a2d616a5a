"""The keys that work everywhere (the app's), one line each.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# fmt: off
APP_BINDINGS = [
    Binding("escape", "emergency_stop", "STOP", show=False, priority=True, id="app.stop", tooltip="emergency stop: drop every waiting move, end sequences, live link off, cancel a half-typed value; in a dialog with nothing moving it only closes the dialog"),
    Binding("f1", "help", "help", show=False, id="app.help", tooltip="this help: every key"),
    Binding("f6", "messages", "messages", show=False, id="app.messages", tooltip="the message history: the last messages of every pane, each in full"),
    Binding("f2", "show_tab('command')", "Command tab", show=False, id="app.tab-command", tooltip="show the Command pane"),
    Binding("f3", "show_tab('dh')", "D-H Assist tab", show=False, id="app.tab-dh", tooltip="show the D-H Assist pane"),
    Binding("f4", "show_tab('waypoints')", "Waypoints tab", show=False, id="app.tab-waypoints", tooltip="show the Waypoints pane"),
    Binding("f5", "show_tab('serial')", "Serial tab", show=False, id="app.tab-serial", tooltip="show the Serial pane"),
    Binding("T", "tip_path", "tip path", show=False, id="app.tip-path", tooltip="every view shows the tip's path: off, the move to the selected waypoint, every move of the program (each piece's ends marked)"),
    Binding("C", "tip_compare", "joint vs line", show=False, id="app.tip-compare", tooltip="every view shows the joint-move curve and the straight line into the selected waypoint together"),
    Binding("f7", "pendant", "pendant", id="app.pendant", tooltip="the virtual arm's teach pendant: MODE+CLEAR, MODE+ZERO, MODE+RUN, STOP and the jog keys (F7 again closes it)"),
    Binding("q", "quit", "quit", show=False, id="app.quit", tooltip="quit (the arm stays where it is)"),
]
# fmt: on
