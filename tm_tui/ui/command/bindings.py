"""The Command pane's keys, one line each.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# keys the footer shows as one entry
JOG = Binding.Group("jog", compact=True)
XYZ = Binding.Group("x y z", compact=True)

# fmt: off
COMMAND_BINDINGS = [
    Binding("left,minus", "jog(-1)", "jog -", group=JOG, id="command.jog-minus", tooltip="jog the selected row down one step"),
    Binding("right,plus,equals_sign", "jog(1)", "jog +", group=JOG, id="command.jog-plus", tooltip="jog the selected row up one step"),
    Binding("up,k", "select(-1)", "select up", show=False, id="command.select-up", tooltip="select the row above (joints, grip, x y z pitch roll)"),
    Binding("down,j", "select(1)", "select down", show=False, id="command.select-down", tooltip="select the row below"),
    Binding("1", "select_row(0)", "select trunk", show=False, id="command.select-trunk", tooltip="select the trunk row"),
    Binding("2", "select_row(1)", "select shoulder", show=False, id="command.select-shoulder", tooltip="select the shoulder row"),
    Binding("3", "select_row(2)", "select elbow", show=False, id="command.select-elbow", tooltip="select the elbow row"),
    Binding("4", "select_row(3)", "select pitch", show=False, id="command.select-pitch", tooltip="select the pitch row"),
    Binding("5", "select_row(4)", "select roll", show=False, id="command.select-roll", tooltip="select the roll row"),
    Binding("6", "select_row(5)", "select grip", show=False, id="command.select-grip", tooltip="select the grip row"),
    Binding("x", "jog_axis('x', 1)", "x +", group=XYZ, id="command.x-plus", tooltip="move the target +one step in x (mm)"),
    Binding("X", "jog_axis('x', -1)", "x -", group=XYZ, id="command.x-minus", tooltip="move the target -one step in x (mm)"),
    Binding("y", "jog_axis('y', 1)", "y +", group=XYZ, id="command.y-plus", tooltip="move the target +one step in y (mm)"),
    Binding("Y", "jog_axis('y', -1)", "y -", group=XYZ, id="command.y-minus", tooltip="move the target -one step in y (mm)"),
    Binding("z", "jog_axis('z', 1)", "z +", group=XYZ, id="command.z-plus", tooltip="move the target +one step in z (mm)"),
    Binding("Z", "jog_axis('z', -1)", "z -", group=XYZ, id="command.z-minus", tooltip="move the target -one step in z (mm)"),
    Binding("p", "jog_axis('pitch', 1)", "pitch +", show=False, id="command.pitch-plus", tooltip="turn the hand's pitch +one step (deg)"),
    Binding("P", "jog_axis('pitch', -1)", "pitch -", show=False, id="command.pitch-minus", tooltip="turn the hand's pitch -one step (deg)"),
    Binding("o", "jog_axis('roll', 1)", "roll +", show=False, id="command.roll-plus", tooltip="turn the hand's roll +one step (deg)"),
    Binding("O", "jog_axis('roll', -1)", "roll -", show=False, id="command.roll-minus", tooltip="turn the hand's roll -one step (deg)"),
    Binding("g", "jog_grip(1)", "open grip", show=False, id="command.grip-open", tooltip="open the gripper one step (mm)"),
    Binding("G", "jog_grip(-1)", "close grip", show=False, id="command.grip-close", tooltip="close the gripper one step (mm)"),
    Binding("t", "type_target", "type target", show=False, id="command.type-target", tooltip="type an exact target on one line: x=300 z=100 pitch=-90, or q2=30 grip=25"),
    Binding("s", "cycle_step", "step", id="command.step", tooltip="jog step: fine 0.5, medium 2, coarse 10 (mm, deg)"),
    Binding("h", "home", "home", id="command.home", tooltip="home: every joint 0, gripper closed (model)"),
    Binding("i", "implement", "implement", id="command.implement", tooltip="implement the current pose on the arm: read it, check the path, move"),
    Binding("l", "live_link", "live", id="command.live-link", tooltip="live link on/off: the arm follows every jog"),
    Binding("r", "record", "record", id="command.record", tooltip="record the current pose as a waypoint"),
    Binding("a", "read_arm", "read arm", show=False, id="command.read-arm", tooltip="read from arm: the model takes the arm's actual pose (pendant teaching)"),
    Binding("b", "cycle_branch", "IK branch", show=False, id="command.branch", tooltip="switch the IK branch (elbow up / down ...) when another one reaches"),
    Binding("f", "triads", "frames", show=False, id="command.triads", tooltip="show or hide the frame triads (x red, y green, z blue)"),
    Binding("v", "cycle_layout", "views", show=False, id="command.views", tooltip="views: all four, or one of them large (cycles)"),
    Binding("left_square_bracket", "turn(-15, 0)", "3D left", show=False, id="command.az-minus", tooltip="turn the 3D view left (azimuth -15 deg)"),
    Binding("right_square_bracket", "turn(15, 0)", "3D right", show=False, id="command.az-plus", tooltip="turn the 3D view right (azimuth +15 deg)"),
    Binding("left_curly_bracket", "turn(0, -10)", "3D down", show=False, id="command.el-minus", tooltip="tilt the 3D view down (elevation -10 deg)"),
    Binding("right_curly_bracket", "turn(0, 10)", "3D up", show=False, id="command.el-plus", tooltip="tilt the 3D view up (elevation +10 deg)"),
]
# fmt: on
