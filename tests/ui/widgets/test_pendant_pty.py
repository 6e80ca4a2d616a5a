"""The on-screen pendant in the real ``tm-tui`` in a pseudo-terminal: F7 and the keys after it
arrive in one write (a laggy SSH link), and each acts on the virtual arm, in order."""

import re

from tests.ui.pty_app import PtyApp

F7 = b"\x1b[18~"  # what an xterm sends


def test_f7_and_jog_keys_typed_together_jog_the_arm_and_a_takes_the_pose(tmp_path):
    app = PtyApp(tmp_path, cols=100, rows=30)
    try:
        assert app.started()
        assert app.wait_for(lambda t: "arm idle" in t), app.screen.text()
        app.write(F7 + b"3--")  # open the pendant, pick the elbow, jog it down twice
        assert app.wait_for(lambda t: "counters 0,0,100,0,0,100" in t), app.screen.text()
        assert app.wait_for(lambda t: "still" in t)
        app.write(b"a" + F7)  # the model takes the pendant's pose; close
        assert app.wait_for(lambda t: re.search(r"3 elbow +-8\.7°", t)), app.screen.text()
        assert app.wait_for(lambda t: "Virtual pendant" not in t), app.screen.text()
    finally:
        app.close()
