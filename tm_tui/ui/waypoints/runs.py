"""The Waypoints pane's runs on the arm: implement the entire sequence online, Save to
TeachMover (download and read back), run the stored program.

Mixed into ``WaypointsPane``: what it needs from the pane is declared at the top of the class
(``tests/ui/waypoints/test_mixins.py`` checks nothing else is used, and that the pane's
``__init__`` sets each of them). Every run goes through the app's controller, one job at a
time on its lane; progress and the outcome come back on the UI thread. The app's Esc sets the
controller's cancel event, which ends an online run before its next move.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rich.text import Text

from tm_tui.core.plan import format_seconds, program_seconds
from tm_tui.ui.widgets.pendant import virtual_pendant
from tm_tui.workbench.session import PICK_PORT

if TYPE_CHECKING:
    from textual.app import App

    from tm_tui.core.safety import ProgramReport, SafetyResult
    from tm_tui.ui.waypoints.grid import WaypointGrid
    from tm_tui.workbench.session import Session

JOB_WORDS = {
    "run": "running the program",
    "download": "downloading",
    "stored": "playing its stored program",
}


class ArmRuns:
    """What the pane does with the arm."""

    # --- what it needs from the pane (WaypointsPane sets or defines each of these) -----------
    app: App[Any]
    session: Session
    grid: WaypointGrid | None
    report: ProgramReport | None  # the program's safety check, from the pane's last sync
    loop: SafetyResult | None  # the move from the last waypoint back home
    job: str | None  # "run", "download" or "stored" while the arm works (JOB_WORDS)
    job_row: int | None  # the row the arm is at or moving to
    _run_rows: list  # an online run's executed steps, speeds resolved (set as the run starts)

    if TYPE_CHECKING:

        def say(self, text: str, level: str = "info") -> None: ...
        def _busy(self, what: str) -> bool: ...
        def _sync(self, force: bool = False) -> None: ...
        def _progress(self, fraction: float | None, text: str) -> None: ...
        def _hide_progress(self) -> None: ...
        def _end_animation_quietly(self) -> None: ...

    def _controller(self, what: str):
        ctl = getattr(self.app, "controller", None)
        if ctl is None or not self.session.connection.connected:
            why = self.session.connection.message or "offline"
            self.say(f"cannot {what}: no arm connected, {PICK_PORT} ({why})", "warning")
            return None
        return ctl

    def _refuse_unsafe(self, doing: str) -> bool:
        """True (and say why) when the program fails its safety check."""
        bad = self.report.failures() if self.report is not None else []
        if bad:
            what, i, result = bad[0]
            where = f"the move to waypoint {i + 1}" if what == "move" else f"waypoint {i + 1}"
            more = f" (and {len(bad) - 1} more)" if len(bad) > 1 else ""
            self.say(f"refusing to {doing}: {where}: {result.message}{more}", "error")
            self.grid.move_cursor(row=i)
            return True
        if self.loop is not None and not self.loop.ok:
            self.say(
                f"refusing to {doing}: the move from the last waypoint back home: "
                f"{self.loop.message}",
                "error",
            )
            return True
        return False

    def _rows(self):
        """The joint moves the arm makes, speeds resolved: a line move is one per piece."""
        from tm_tui.core.line_move import executed_steps

        return executed_steps(self.session.profile, self.session.program)

    def action_run_online(self) -> None:
        """Implement the entire sequence: home first, then each waypoint (Esc stops)."""
        from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

        if self._busy("run the program") or self._refuse_unsafe("run the program"):
            return
        if len(self.session.program.waypoints) < 2:
            self.say("add waypoints first: the program is only home", "warning")
            return
        if self._controller("run the program") is None:
            return
        n = len(self.session.program.waypoints)
        moves = len(self._rows())  # a line move is one move per piece
        secs = program_seconds(self.session.profile, self.session.program) or 0.0
        body = Text.assemble(
            f"The arm goes home, then to waypoints 2..{n} in turn: {moves} moves, about "
            f"{format_seconds(secs)}. Every move is checked again from where the arm stands before "
            "anything is sent.\n",
            ("Esc stops after the move under way", "bold"),
            " and sends nothing further; the arm stays where it is.",
        )
        self.app.push_screen(
            ConfirmScreen("Run the program on the arm", body, [Choice("enter", "run", "run")]),
            lambda answer: self._start_run() if answer == "run" else None,
        )

    def _start_run(self) -> None:
        ctl = self._controller("run the program")
        if ctl is None:
            return
        self._end_animation_quietly()
        rows = self._rows()
        self.job, self.job_row = "run", 0
        self._run_rows = rows
        self._sync()
        self._progress(0.0, f"going home (move 1 of {len(rows)})")
        self.say("running the program on the arm: Esc stops between moves")
        ctl.run_sequence(
            rows[1:], speed=rows[0].speed, progress=self._run_progress, done=self._run_done
        )

    def _run_progress(self, done: int, total: int) -> None:
        if self.job != "run":
            return
        rows = self._run_rows
        reached = rows[min(done, len(rows)) - 1]
        self.session.set_actual(reached.q_deg, reached.grip_mm)  # the ghost follows the arm
        self.job_row = rows[min(done, len(rows) - 1)].index
        nxt = f"moving to {rows[done].label}" if done < total else "done"
        self._progress(done / total, f"{done} of {total} moves, at {reached.label}; {nxt}")
        self._sync()

    def _run_done(self, outcome) -> None:
        self.job, self.job_row = None, None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            why = explain(outcome)
            if "nothing was sent" not in why:
                why += "; nothing further was sent"
            self.say(f"the run stopped: {why}", "error")
            return
        if outcome.cancelled:
            at = self._run_rows[max(outcome.moves_done, 1) - 1].label
            self.say(
                f"STOPPED after {outcome.moves_done} of {outcome.moves_total} moves; "
                f"nothing further was sent. The arm stands at {at}.",
                "error",
            )
            return
        at = self._run_rows[-1].number
        self.say(f"done: {outcome.moves_total} moves; the arm is at waypoint {at}")

    def action_save_to_arm(self) -> None:
        """Save to TeachMover: check, refuse a program too long for the memory, download with
        @QWRITE, read back with @QDUMP, report."""
        from tm_tui.core.program import ProgramTooLongError, check_fits_memory, stored_step_count
        from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

        s = self.session
        if self._busy("download") or self._refuse_unsafe("download the program"):
            return
        try:
            check_fits_memory(s.profile, s.program)
        except ProgramTooLongError as exc:
            self.say(f"cannot download: {exc}; nothing was sent", "error")
            return
        ctl = self._controller("download the program")
        if ctl is None:
            return
        n, cap = stored_step_count(s.profile, s.program), s.profile.program_steps
        virtual = virtual_pendant(self.app) is not None
        body = Text.assemble(
            "First press ",
            ("MODE+CLEAR", "bold"),
            " on the pendant: the arm keeps steps "
            "from an earlier, longer program and would play them too (the read-back shows "
            "them).\n",
            "As the report's program does, the arm first goes home (the move checked like any "
            "other) and its counters are read to confirm it stands there: MODE+RUN plays step 1 "
            "from where the arm is. ",
            f"Then {n} {'step' if n == 1 else 'steps'} ({n} of {cap} in memory) are written "
            "with @QWRITE and read back "
            "with @QDUMP; that does not move the arm. MODE+RUN on the pendant then loops the "
            "program; p here plays it once.",
        )
        choices = [Choice("enter", "home, then download", "home")]
        if virtual:
            choices.append(Choice("c", "MODE+CLEAR the virtual arm, home, download", "clear"))
        choices.append(Choice("w", "download where it stands", "stay"))
        self.app.push_screen(
            ConfirmScreen("Save to TeachMover", body, choices),
            lambda answer: (
                self._start_download(answer == "clear", home=answer != "stay") if answer else None
            ),
        )

    def _start_download(self, clear: bool, *, home: bool = True) -> None:
        ctl = self._controller("download the program")
        if ctl is None:
            return
        pendant = virtual_pendant(self.app)
        if clear and pendant is not None:
            try:
                self.say(f"virtual pendant, MODE+CLEAR: {pendant.clear()}")
            except Exception as exc:  # PendantError: it is moving the arm
                self.say(f"not downloaded: {exc}", "error")
                return
        self._end_animation_quietly()
        rows = self._rows()
        self.job, self.job_row = "download", 0
        self._sync()
        self._progress(0.0, f"writing step 1 of {len(rows)}")

        def progress(done: int, total: int) -> None:
            if self.job == "download":
                self.job_row = rows[min(done, total - 1)].index
                self._progress(
                    done / (total + 1),
                    f"wrote step {done} of {total}" + ("; reading back" if done == total else ""),
                )
                self._sync()

        ctl.download(rows, progress=progress, done=self._download_done, home_first=home)

    def _download_done(self, outcome) -> None:
        self.job, self.job_row = None, None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            self.say(f"not downloaded: {explain(outcome)}", "error")
            return
        if not outcome.ok:
            first = outcome.differences[0]
            more = len(outcome.differences) - 1
            self.say(
                f"the arm's memory does not hold what was written: {first}"
                + (f" (and {more} more differences)" if more else ""),
                "error",
            )
            if len(outcome.readback) > len(outcome.written):
                self._offer_clear(len(outcome.readback) - len(outcome.written))
            return
        loops = "MODE+RUN on the pendant loops it"
        if virtual_pendant(self.app) is not None:
            loops += " (F7 then r on the virtual arm)"
        self.say(
            f"stored and verified: {len(outcome.written)} steps written and read back "
            f"in {format_seconds(outcome.seconds)}; p runs it, {loops}"
        )

    def _offer_clear(self, extra: int) -> None:
        """Steps left from an earlier program: on the virtual arm, offer the MODE+CLEAR the
        message asks for (a real arm's pendant is in the student's hands)."""
        from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

        if virtual_pendant(self.app) is None:
            return
        body = Text.assemble(
            f"The arm holds {extra} more step{'s' if extra > 1 else ''} after yours, from an "
            "earlier program: MODE+RUN would play them too. On a real arm you press ",
            ("MODE+CLEAR", "bold"),
            " on the pendant and download again; this arm is virtual, so tm-tui can press it.",
        )
        self.app.push_screen(
            ConfirmScreen(
                "Steps left from an earlier program",
                body,
                [Choice("c", "clear the virtual arm and download again", "clear")],
            ),
            lambda answer: self._start_download(True) if answer == "clear" else None,
        )

    def action_run_stored(self) -> None:
        """@RUN: play the program stored in the arm once (every move checked first)."""
        from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

        if self._busy("run the stored program"):
            return
        if self._controller("run the stored program") is None:
            return
        body = Text.assemble(
            "The arm plays the program in its memory once (@RUN). tm-tui reads the memory "
            "first and checks every move it will make.\n",
            ("Esc cannot stop a stored program", "bold"),
            ": the pendant's STOP key does"
            + (" (F7 then Space on the virtual arm)." if virtual_pendant(self.app) else "."),
        )
        self.app.push_screen(
            ConfirmScreen("Run the stored program", body, [Choice("enter", "run", "run")]),
            lambda answer: self._start_stored() if answer == "run" else None,
        )

    def _start_stored(self) -> None:
        ctl = self._controller("run the stored program")
        if ctl is None:
            return
        self._end_animation_quietly()
        self.job, self.job_row = "stored", None
        # the arm says nothing until the program ends: a bar that pulses, for as long as it runs
        stop = "STOP on the pendant stops it"
        if virtual_pendant(self.app) is not None:
            stop += "; F7 then Space is the virtual arm's"
        self._progress(None, f"the arm is playing its stored program ({stop})")
        self.say("running the stored program (@RUN)")
        ctl.run_stored(done=self._stored_done)

    def _stored_done(self, outcome) -> None:
        self.job = None
        self._hide_progress()
        self._sync()
        if isinstance(outcome, BaseException):
            self.say(f"the stored program did not run: {explain(outcome)}", "error")
            return
        self.session.set_actual(outcome.q_deg, outcome.grip_mm)
        self.say(f"the stored program ran: the arm is at {self._where(outcome.steps)}")

    def _where(self, steps) -> str:
        """Counters in words: which waypoint of the open program they are (if one), then the
        joint angles and grip."""
        from tm_tui.core.plan import waypoint_targets
        from tm_tui.core.program import ProgramEditError
        from tm_tui.protocol.decode import describe_joints

        s = self.session
        try:
            targets = waypoint_targets(s.profile, s.program)
        except ProgramEditError:
            targets = []
        here = tuple(int(v) for v in steps)
        numbers = [i + 1 for i, t in enumerate(targets) if tuple(t) == here]
        which = f"waypoint {numbers[-1]} of {s.program.name}" if numbers else "a pose"
        if not numbers:
            which += " that is no waypoint of the open program"
        return f"{which}: {describe_joints(s.profile, here)}"


def explain(exc: BaseException) -> str:
    return " ".join([str(exc) or type(exc).__name__, *getattr(exc, "__notes__", [])])
