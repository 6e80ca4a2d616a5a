"""The virtual arm's teach pendant on screen (F7): MODE+CLEAR, MODE+ZERO, MODE+RUN, STOP and
the jog keys, acting on the in-process virtual arm exactly as its pendant's keys do.

The pendant acts on the arm, not on the app's model: a jog moves the arm away from where the
app thinks it is. The app learns of it the way it learns of a real pendant, by reading the
arm: after each pendant move the dialog asks for one read, so the ghost shows the difference,
and ``a`` (here or in the Command pane) takes the pendant's pose into the model. A real arm's
pendant is in the student's hands: F7 then says so and opens nothing.

The dialog draws the counters again when a key acts and when a pendant move ends (the
pendant's ``on_change``, posted to the UI thread); while the arm moves, a timer follows it,
and stops with it (an idle dialog uses no CPU).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import Static

from tm_tui.ui.widgets.dialogs import Dialog
from tm_tui.ui.widgets.pendant_bindings import PENDANT_BINDINGS

if TYPE_CHECKING:
    from textual.app import App

    from tm_tui.emulator.pendant import Pendant
    from tm_tui.emulator.pendant_keys import PendantPad

FOLLOW_S = 0.1  # how often the counters are drawn while the arm moves


def virtual_pendant(app: App) -> Pendant | None:
    """The pendant of the in-process virtual arm, if that is the arm the app is connected to
    (a real port, or no arm: None)."""
    ctl = getattr(app, "controller", None)
    if ctl is None or ctl.kind != "virtual" or ctl.server is None:
        return None
    return ctl.server.arm.pendant


def why_no_pendant(app: App) -> str:
    """Why F7 opens nothing, in words the student can act on."""
    ctl = getattr(app, "controller", None)
    if ctl is not None and ctl.kind == "port":
        where = ctl.port or "a serial port"
        return (
            f"the on-screen pendant drives the virtual arm only; this is a real arm on {where}: "
            "use the teach pendant on its cable"
        )
    return "the virtual arm is not running yet (connecting, or disconnected: F5 reconnects)"


class PendantChanged(Message):
    """A pendant move ended (posted from the pendant's thread)."""


class PendantScreen(Dialog[None]):
    """The pendant's keys, the arm's counters and memory, and what the last key did."""

    DEFAULT_CSS = """
    PendantScreen {
        align: center bottom;  /* the views above stay in sight: the ghost moves as it jogs */
    }
    PendantScreen > Vertical {
        width: 80;
    }
    """
    BINDINGS = PENDANT_BINDINGS

    def __init__(self, pendant: Pendant, *, read_arm=None) -> None:
        from tm_tui.emulator.pendant_keys import PendantPad  # when F7 opens it, not at start

        super().__init__()
        self.pendant = pendant
        self.pad: PendantPad = PendantPad(pendant)
        self.read_arm = read_arm  # read_arm(adopt): the app reads the arm (the ghost, or the model)
        self.outcome = Text("")
        self.keep_running = False  # closed with F7: a MODE+RUN loop goes on (Esc stops it)
        self._follow = None

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Static("Virtual pendant", classes="dialog-title")
            yield Static(
                "It acts on the virtual arm itself, as a real pendant does: the app sees it when "
                "it reads the arm (the ghost); a takes that pose into the model.",
                classes="dialog-hint",
            )
            yield Static(id="pendant-state")
            yield Static(id="pendant-outcome")
            yield Static(self._keys(), id="pendant-keys", classes="dialog-hint")

    def on_mount(self) -> None:
        self.pendant.on_change = self._changed_elsewhere
        self._draw()

    def on_unmount(self) -> None:
        if self.pendant.on_change == self._changed_elsewhere:
            self.pendant.on_change = None
        self._stop_following()
        if not self.keep_running and self.pendant.busy:
            self.pendant.stop()  # Esc, the emergency stop, stops what the pendant moves too

    # --- keys --------------------------------------------------------------------------------

    def action_pad(self, action: str) -> None:
        said = self.pad.act(action)
        error = said.startswith("error: ")
        self.outcome = Text(said.removeprefix("error: "), style="bold red" if error else "")
        self._draw()
        if not error and action in ("zero", "stop"):
            self._read()  # the counters changed at once: the ghost follows
        if self.pendant.arm.moving or self.pendant.busy:
            self._start_following()

    def action_close(self) -> None:
        """F7 again: close, and let a MODE+RUN loop go on (Esc, the emergency stop, stops it)."""
        self.keep_running = True
        self.dismiss(None)

    def action_adopt(self) -> None:
        if self.read_arm is not None:
            self.read_arm(True)
        self.outcome = Text("the model takes the arm's pose (read from the arm)")
        self._draw()

    # --- the display -------------------------------------------------------------------------

    def _changed_elsewhere(self) -> None:
        self.post_message(PendantChanged())  # from the pendant's thread: never blocks it

    @on(PendantChanged)
    def _pendant_changed(self) -> None:
        self._draw()
        self._read()  # a pendant move ended: the app's next read of the arm shows where

    def _read(self) -> None:
        if self.read_arm is not None:
            self.read_arm(False)

    def _start_following(self) -> None:
        if self._follow is None:
            self._follow = self.set_interval(FOLLOW_S, self._tick)

    def _stop_following(self) -> None:
        if self._follow is not None:
            self._follow.stop()
            self._follow = None

    def _tick(self) -> None:
        self._draw()
        if not (self.pendant.arm.moving or self.pendant.busy):
            self._stop_following()

    def _draw(self) -> None:
        from tm_tui.protocol.decode import describe_joints

        arm = self.pendant.arm
        counters = arm.counters_now()
        if self.pendant.running:
            doing = (f"MODE+RUN: playing the program, pass {self.pendant.passes + 1}", "bold")
        elif arm.moving:
            doing = ("moving", "bold")
        else:
            doing = ("still", "")
        n = len(arm.memory)
        state = Text.assemble(
            ("counters ", "dim"),
            ",".join(str(c) for c in counters),
            ("   memory ", "dim"),
            f"{n} step{'' if n == 1 else 's'}",
            "   ",
            doing,
            "\n",
            describe_joints(arm.profile, counters),
            "\n",
            ("jog keys act on the ", "dim"),
            (self.pad.joint_name, "bold"),
            (f", {self.pad.size} half-steps a press", "dim"),
        )
        self.query_one("#pendant-state", Static).update(state)
        self.query_one("#pendant-outcome", Static).update(self.outcome)

    def _keys(self) -> Text:
        keys = Text()
        for key, words in (
            ("c", "CLEAR"),
            ("z", "ZERO"),
            ("r", "RUN"),
            ("Space", "STOP"),
            ("1-6", "joint"),
            ("+ -", "jog"),
            ("[ ]", "size"),
            ("a", "take pose"),
            ("F7", "close"),
            ("Esc", "STOP, close"),
        ):
            keys.append(key, "bold")
            keys.append(f" {words} ")
        return keys


def open_pendant(app: App, say) -> None:
    """F7: the virtual arm's pendant (F7 again closes it), or why there is none (``say``)."""
    if isinstance(app.screen, PendantScreen):
        app.screen.action_close()
        return
    pendant = virtual_pendant(app)
    if pendant is None:
        say(why_no_pendant(app), "warning")
        return
    ctl = app.controller  # type: ignore[attr-defined]
    app.push_screen(PendantScreen(pendant, read_arm=lambda adopt: ctl.read(adopt=adopt)))
