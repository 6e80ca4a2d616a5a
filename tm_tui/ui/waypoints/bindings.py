"""The Waypoints pane's keys, one line each.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# fmt: off
WAYPOINTS_BINDINGS = [
    Binding("enter", "edit_cell", "edit", id="waypoints.edit", tooltip="edit the cell (or type a number on it)"),
    Binding("a", "add", "add", id="waypoints.add", tooltip="add the current pose (Command pane) as the last waypoint"),
    Binding("i", "insert", "insert", show=False, id="waypoints.insert", tooltip="insert the current pose after the selected waypoint"),
    Binding("d,delete", "delete", "delete", id="waypoints.delete", tooltip="delete the selected waypoint"),
    Binding("c", "duplicate", "duplicate", show=False, id="waypoints.duplicate", tooltip="duplicate the selected waypoint"),
    Binding("shift+up,K", "move(-1)", "move up", show=False, id="waypoints.move-up", tooltip="move the selected waypoint up"),
    Binding("shift+down,J", "move(1)", "move down", show=False, id="waypoints.move-down", tooltip="move the selected waypoint down"),
    Binding("s", "set_from_pose", "set", show=False, id="waypoints.set", tooltip="Set Waypoint: the selected waypoint takes the current pose"),
    Binding("A", "approach", "approach", show=False, id="waypoints.approach", tooltip="APPROS: insert a waypoint N mm above the selected one (along the tool axis, or straight up), then a line down to it"),
    Binding("U", "approach(True)", "depart", show=False, id="waypoints.depart", tooltip="DEPARTS: insert after the selected waypoint one N mm above it (along the tool axis, or straight up), reached by a line"),
    Binding("g", "go_to", "go to", show=False, id="waypoints.go-to", tooltip="go to the selected waypoint (the model; the arm follows with the live link on)"),
    Binding("u,ctrl+z", "undo", "undo", id="waypoints.undo", tooltip="undo the last edit"),
    Binding("ctrl+y,ctrl+r", "redo", "redo", show=False, id="waypoints.redo", tooltip="redo what was undone"),
    Binding("m", "animate(0)", "animate", id="waypoints.animate", tooltip="animate the whole program in the views"),
    Binding("M", "animate(1)", "animate from here", show=False, id="waypoints.animate-here", tooltip="animate from the selected waypoint"),
    Binding("space", "pause", "pause", show=False, id="waypoints.pause", tooltip="pause or resume the animation"),
    Binding("n", "step", "step", show=False, id="waypoints.step", tooltip="step the animation to the next waypoint"),
    Binding("x", "stop_animation", "stop", show=False, id="waypoints.stop", tooltip="stop the animation (Esc stops it too)"),
    Binding("f", "animation_rate", "faster", show=False, id="waypoints.rate", tooltip="animation speed: 1x, 2x, 4x, 8x, 0.5x the arm's"),
    Binding("I", "run_online", "run on arm", id="waypoints.run", tooltip="implement the entire sequence on the arm: home first, every move checked, Esc stops between moves"),
    Binding("w", "save_to_arm", "save to arm", id="waypoints.download", tooltip="Save to TeachMover: store the program in the arm's memory (@QWRITE) and read it back (@QDUMP)"),
    Binding("p", "run_stored", "run stored", show=False, id="waypoints.run-stored", tooltip="run the program stored in the arm (@RUN)"),
    Binding("ctrl+s", "save", "save", id="waypoints.save", tooltip="save the program to its file"),
    Binding("l", "toggle_move", "line/joint", id="waypoints.move-type", tooltip="the move to the selected waypoint: joint (motors together, the tip curves) or line (the tip goes straight)"),
    Binding("S", "save_as", "save as", show=False, id="waypoints.save-as", tooltip="save the program to another file (.toml; .csv for the grid)"),
    Binding("ctrl+o", "open", "open", show=False, id="waypoints.open", tooltip="open a program file"),
    Binding("ctrl+n", "new", "new", show=False, id="waypoints.new", tooltip="a new program (only home)"),
    Binding("N", "rename", "name", show=False, id="waypoints.rename", tooltip="the program's name (and its one-line description)"),
    Binding("D", "default_speed", "default speed", show=False, id="waypoints.default-speed", tooltip="the program's default speed: for every waypoint without its own"),
    Binding("t", "toggle_columns", "joints/tip", show=False, id="waypoints.columns", tooltip="narrow screens: show the joints or the tip's x y z"),
    Binding("P", "chart_tip", "chart: tip", show=False, id="waypoints.chart-tip", tooltip="the chart: every joint by waypoint, or the tip's x, y, z over the run's time"),
    Binding("v", "toggle_lower", "chart", show=False, id="waypoints.chart", tooltip="show or hide the chart and the 3D view"),
]
# fmt: on
