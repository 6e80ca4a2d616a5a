"""The D-H Assist pane's keys, one line each.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# fmt: off
DH_BINDINGS = [
    # the grid handles these itself, in order (see grid.py); listed for F1 help and the palette
    Binding("up", "grid_move(-1, 0)", "frame up", show=False, id="dh.up", tooltip="the frame above becomes the active frame"),
    Binding("down", "grid_move(1, 0)", "frame down", show=False, id="dh.down", tooltip="the frame below becomes the active frame"),
    Binding("left", "grid_move(0, -1)", "parameter left", show=False, id="dh.left", tooltip="select the parameter to the left (d, θ, a, α, offset, q, limits)"),
    Binding("right", "grid_move(0, 1)", "parameter right", show=False, id="dh.right", tooltip="select the parameter to the right"),
    Binding("enter", "edit", "type", show=False, id="dh.edit", tooltip="type a value for the selected cell (a digit, - + or . starts typing too)"),
    # the nudges are keys that cannot start a number: a digit, a sign or "." types a value
    Binding("greater_than_sign", "nudge(1, False)", "nudge", key_display="< >", id="dh.nudge-up", tooltip="nudge the selected parameter up a fine step (1 mm or 1°)"),
    Binding("less_than_sign", "nudge(-1, False)", "nudge down", show=False, id="dh.nudge-down", tooltip="nudge the selected parameter down a fine step"),
    Binding("right_parenthesis", "nudge(1, True)", "coarse", key_display="( )", id="dh.coarse-up", tooltip="nudge the selected parameter up a coarse step (10 mm or 15°)"),
    Binding("left_parenthesis", "nudge(-1, True)", "coarse down", show=False, id="dh.coarse-down", tooltip="nudge the selected parameter down a coarse step"),
    Binding("m", "toggle_mode", "build/move", id="dh.mode", tooltip="Build mode (edit the structure) or Move mode (move the joints only)"),
    Binding("t", "toggle_joint", "R/P", id="dh.joint", tooltip="make the active frame's joint revolute or prismatic"),
    Binding("n", "frame_count", "frames", id="dh.frames", tooltip="set the total number of frames"),
    Binding("c", "toggle_convention", "std/Craig", show=False, id="dh.convention", tooltip="standard or modified (Craig) D-H convention"),
    Binding("s", "step(1)", "step", id="dh.step", tooltip="step-through: the four elementary motions that build the active frame"),
    Binding("S", "step(-1)", "step back", show=False, id="dh.step-back", tooltip="step-through: one motion back"),
    Binding("l", "toggle_links", "links", show=False, id="dh.links", tooltip="show or hide the links"),
    Binding("f", "toggle_frames", "frames on/off", show=False, id="dh.show-frames", tooltip="show or hide the frame triads (the active frame always shows)"),
    Binding("p", "toggle_panel", "A/T or table", show=False, id="dh.panel", tooltip="beside the views: the active frame's A_i and T_0i, or the m x 4 D-H table"),
    Binding("y", "copy", "copy", show=False, id="dh.copy", tooltip="copy the matrices (or the m x 4 table) to the clipboard"),
    Binding("v", "cycle_view", "view", id="dh.view", tooltip="all four views, or one: 3D, front, side, top"),
    Binding("z", "fit", "fit", show=False, id="dh.fit", tooltip="zoom the views to fit the arm"),
    Binding("left_square_bracket", "turn(-15, 0)", "3D left", show=False, id="dh.az-minus", tooltip="turn the 3D view left (azimuth -15 deg)"),
    Binding("right_square_bracket", "turn(15, 0)", "3D right", show=False, id="dh.az-plus", tooltip="turn the 3D view right (azimuth +15 deg)"),
    Binding("left_curly_bracket", "turn(0, -10)", "3D down", show=False, id="dh.el-minus", tooltip="tilt the 3D view down (elevation -10 deg)"),
    Binding("right_curly_bracket", "turn(0, 10)", "3D up", show=False, id="dh.el-plus", tooltip="tilt the 3D view up (elevation +10 deg)"),
    Binding("h", "home", "home", show=False, id="dh.home", tooltip="every joint variable back to 0 (or its nearest limit)"),
    Binding("u", "undo", "undo", id="dh.undo", tooltip="undo the last change of the table"),
    Binding("U", "redo", "redo", show=False, id="dh.redo", tooltip="redo what undo undid"),
    Binding("o", "open", "open", id="dh.open", tooltip="open a preset (TeachMover, PUMA 560, ...), a file, or an empty table"),
    Binding("ctrl+s", "save", "save", show=False, id="dh.save", tooltip="save the D-H table as a TOML file"),
    Binding("e", "export", "export", id="dh.export", tooltip="export the table as Markdown (.md) or LaTeX (.tex), the matrices as .txt"),
]
# fmt: on
