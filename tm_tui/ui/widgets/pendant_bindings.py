"""The virtual pendant dialog's keys (F7), one line each: the same keys as in ``tm-tui
emulate``'s terminal (``emulator/pendant_keys.py``), each acting through ``PendantPad``.

Each binding: the keys, the action, the footer's word, then its id (F1, the command
palette and tests/test_readme.py know a key by it) and the help text F1 shows. A table
reads best one row a line, so this file is exempt from the line length (pyproject.toml)."""

from textual.binding import Binding

# fmt: off
PENDANT_BINDINGS = [
    Binding("c", "pad('clear')", "CLEAR", id="pendant.clear", tooltip="MODE+CLEAR: empty the virtual arm's program memory"),
    Binding("z", "pad('zero')", "ZERO", id="pendant.zero", tooltip="MODE+ZERO: zero the counters where the arm stands (calibrate at home)"),
    Binding("r", "pad('run')", "RUN", id="pendant.run", tooltip="MODE+RUN: play the stored program in a loop until STOP"),
    Binding("space", "pad('stop')", "STOP", id="pendant.stop", tooltip="STOP: stop the move under way (a @STEP answers 0) and MODE+RUN"),
    Binding("1", "pad('select(1)')", "trunk", id="pendant.trunk", tooltip="the jog keys act on the trunk"),
    Binding("2", "pad('select(2)')", "shoulder", id="pendant.shoulder", tooltip="the jog keys act on the shoulder (the forearm keeps its angle to the ground)"),
    Binding("3", "pad('select(3)')", "elbow", id="pendant.elbow", tooltip="the jog keys act on the elbow (the hand keeps its angle to the ground)"),
    Binding("4", "pad('select(4)')", "pitch", id="pendant.pitch", tooltip="the jog keys act on the wrist's pitch"),
    Binding("5", "pad('select(5)')", "roll", id="pendant.roll", tooltip="the jog keys act on the wrist's roll"),
    Binding("6", "pad('select(6)')", "grip", id="pendant.grip", tooltip="the jog keys act on the gripper"),
    Binding("plus,equals_sign", "pad('jog(1)')", "jog +", id="pendant.jog-plus", tooltip="jog the chosen joint + (up, to the left, the grip opening)"),
    Binding("minus", "pad('jog(-1)')", "jog -", id="pendant.jog-minus", tooltip="jog the chosen joint -"),
    Binding("left_square_bracket", "pad('resize(-1)')", "smaller", id="pendant.smaller", tooltip="smaller jogs (10, 50, 200, 1000 half-steps a press)"),
    Binding("right_square_bracket", "pad('resize(1)')", "larger", id="pendant.larger", tooltip="larger jogs"),
    Binding("f7", "close", "close", id="pendant.close", tooltip="close the pendant (a MODE+RUN loop goes on; Esc stops it and closes)"),
    Binding("a", "adopt", "take pose", id="pendant.adopt", tooltip="the model takes the pose the pendant left the arm in (as a in the Command pane)"),
]
# fmt: on
