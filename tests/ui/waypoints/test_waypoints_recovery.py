"""Nothing is lost: the real ``tm-tui FILE`` runs in a pseudo-terminal, the user edits the
program, the process is killed (SIGKILL: no clean-up of any kind), and the next start of the
app offers the unsaved work back."""

import shutil
import time

from tm_tui.core.program import load_program
from tm_tui.ui.app import TmTuiApp
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.widgets.dialogs import RecoveryScreen

from ..pty_app import F4, ROOT, PtyApp


async def test_a_killed_session_is_offered_back_at_the_next_start(tmp_path, journal_folder):
    program = tmp_path / "pick.toml"
    shutil.copy(ROOT / "programs/waypoints/pick_and_place.toml", program)
    original = program.read_text()
    # XDG_STATE_HOME is this test's own folder (conftest); the app marks its first frame
    term = PtyApp(tmp_path, str(program))
    try:
        assert term.started()
        term.read(0.5)  # the other panes mount just after the first frame
        for key in (F4, b"\x1b[B", b"d", b"d"):  # down to waypoint 2, delete it twice
            term.write(key)
            term.read(0.15)
        journals = lambda: list(tmp_path.glob(".pick.toml.*.tm-journal"))  # noqa: E731
        assert term.wait_for(lambda _: journals() and journals()[0].read_text().count("\n") >= 3)
        time.sleep(0.2)
    finally:
        term.close()  # SIGKILL: the app gets no chance to save or tidy up anything
    assert program.read_text() == original  # nothing was saved

    app = TmTuiApp(connect=False)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        await pilot.pause()
        screen = app.screen
        assert isinstance(screen, RecoveryScreen)
        assert len(screen.found) == 1
        rec = screen.found[0]
        assert rec.program_path == program.resolve() and rec.edits == 2
        assert "2 unsaved edits to pick.toml" in rec.summary()
        await pilot.press("enter")  # restore
        await pilot.pause()
        s = app.session
        assert not isinstance(app.screen, RecoveryScreen)
        assert len(s.program.waypoints) == 7 and s.unsaved_changes()
        assert app.active_tab == "waypoints"
        assert app.query_one(WaypointsPane).grid.row_count == 7
        assert "restored 2 unsaved edits" in s.message.text
        s.editor.undo()  # back to the file as it is on disk
        assert s.program == load_program(program, s.profile)
        s.editor.redo()
        await pilot.press("ctrl+s")
        assert len(load_program(program, s.profile).waypoints) == 7
    # saved: nothing is left to recover
    async with TmTuiApp(connect=False).run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        assert not isinstance(pilot.app.screen, RecoveryScreen)
