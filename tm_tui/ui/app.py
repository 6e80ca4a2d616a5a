"""The tm-tui Textual app: a header with the connection, four tabs, a footer with the keys.

``run_app(args)`` is what ``tm-tui`` (no subcommand) calls. With no ``--port`` the virtual
TeachMover starts in-process and the app talks to it through the same serial path a real arm
uses; with ``--port`` it opens that port, and a port that will not open leaves the app running,
disconnected, with the reason in the header.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from functools import partial
from pathlib import Path

from textual import on
from textual.actions import ActionParseResult
from textual.app import App, ComposeResult, SystemCommand
from textual.binding import Binding
from textual.containers import Container
from textual.dom import DOMNode, NoScreen
from textual.lazy import Lazy
from textual.screen import Screen
from textual.widget import Widget
from textual.widgets import ContentSwitcher, Tab, Tabs

from tm_tui.core.arm import ArmProfile, default_profile
from tm_tui.ui import arm_messages as arm
from tm_tui.ui.arm_messages import message_for
from tm_tui.ui.bindings import APP_BINDINGS
from tm_tui.ui.command.pane import CommandPane
from tm_tui.ui.header import SessionHeader
from tm_tui.ui.keys import KeysInOrder
from tm_tui.ui.output_pacing import PacedOutput
from tm_tui.ui.widgets.key_footer import KeyFooter
from tm_tui.ui.widgets.lazy_pane import LazyPane
from tm_tui.ui.widgets.session_signal import session_signal
from tm_tui.workbench.events import ArmEvent
from tm_tui.workbench.session import Session

FIRST_FRAME_ENV = "TM_TUI_FIRST_FRAME_FILE"
# (tab id, title, key) in tab order
TABS = (
    ("command", "Command", "f2"),
    ("dh", "D-H Assist", "f3"),
    ("waypoints", "Waypoints", "f4"),
    ("serial", "Serial", "f5"),
)


# The hidden panes are made (and their modules imported) when their slot first needs them:
# just after the first frame, or sooner for an F-key typed before it. Importing them before
# the first frame cost about a quarter of the start on a slow classroom PC.
def _dh_pane() -> Widget:
    from tm_tui.ui.dh.pane import DHAssistPane

    return DHAssistPane()


def _waypoints_pane() -> Widget:
    from tm_tui.ui.waypoints.pane import WaypointsPane

    return WaypointsPane()


def _serial_pane() -> Widget:
    from tm_tui.ui.serial.pane import SerialPane

    return SerialPane()


HIDDEN_PANES: dict[str, Callable[[], Widget]] = {
    "dh": _dh_pane,
    "waypoints": _waypoints_pane,
    "serial": _serial_pane,
}


class TmTuiApp(KeysInOrder, PacedOutput, App[int]):
    """The TeachMover workbench."""

    CSS_PATH = Path(__file__).with_name("app.tcss")  # also right for subclasses elsewhere
    TITLE = "tm-tui"
    HORIZONTAL_BREAKPOINTS = [(0, "-narrow"), (110, "-wide")]
    VERTICAL_BREAKPOINTS = [(0, "-short"), (34, "-tall")]
    BINDINGS = APP_BINDINGS

    def __init__(
        self,
        *,
        profile: ArmProfile | None = None,
        port: str | None = None,
        baud: int | None = None,
        ascii: bool = False,
        connect: bool = True,
        speedup: float = 1.0,
    ):
        super().__init__()
        self.started = time.perf_counter()
        self.profile = profile or default_profile()
        self.ascii = ascii
        self.session = Session(self.profile)
        # session changes -> widgets: each subscription ends when its widget unmounts
        self.session_changed = session_signal(self, self.session)
        self.port = port
        self.baud = baud
        self.speedup = speedup
        self.controller = None  # the ArmController, made when the app starts connecting
        self._connect = connect
        self.first_frame_s: float | None = None
        self.command_pane: CommandPane | None = None
        self.pane_slots: dict[str, LazyPane] = {}

    # --- layout --------------------------------------------------------------------------------

    def compose(self) -> ComposeResult:
        yield SessionHeader(self.session, ascii=self.ascii, id="session-header")
        self.command_pane = CommandPane(self.session, ascii=self.ascii, id="command-pane")
        # Tabs + ContentSwitcher rather than TabbedContent: the same thing, a third of the
        # start-up cost (the first frame matters on a slow classroom PC)
        tabs = Tabs(*[Tab(title, id=f"tab-{tab}") for tab, title, _ in TABS], id="tabs")
        # F2-F5 switch panes; a focused tab bar (a click on the open tab, or Tab) would
        # swallow the pane's keys, so it never takes the focus (a click still switches)
        tabs.can_focus = False
        yield tabs
        # the hidden panes are made and mount just after the first frame, so it comes sooner
        self.pane_slots = {tab: LazyPane(make) for tab, make in HIDDEN_PANES.items()}
        with ContentSwitcher(initial="command", id="panes"):
            for tab, _, _ in TABS:
                with Container(id=tab, classes="tab-pane"):
                    yield self.pane_slots.get(tab) or self.command_pane
        yield Lazy(KeyFooter())  # the key list follows the first frame by a moment

    def on_mount(self) -> None:
        if self.ascii:
            self.screen.add_class("-ascii")
        self.screen.set_focus(self.query_one(CommandPane))  # now: the first key finds it
        # the first frame comes first; the hidden panes, the serial port and the virtual
        # arm follow it
        self.call_after_refresh(self._first_frame)

    def _first_frame(self) -> None:
        self.first_frame_s = time.perf_counter() - self.started
        marker = os.environ.get(FIRST_FRAME_ENV)
        if marker:  # `tm-tui bench` times the start from outside (monotonic clock, shared)
            with open(marker, "w") as f:
                f.write(repr(time.monotonic()))
        self._bring_in_panes(list(self.pane_slots.values()))

    def _bring_in_panes(self, slots: list[LazyPane]) -> None:
        """Mount the hidden panes one after another, then connect to the arm.

        One at a time, each in its own turn: a key typed meanwhile is handled between two
        panes, not after all three (on a lab machine where a class starts at once, making a
        pane takes seconds). The serial port and the virtual arm come last: the Serial pane
        hears the link's first exchange (connect's read) only if it is listening by then.
        """
        if not slots:
            if self._connect and self.is_running and self.controller is None:
                self.start_controller()
            return

        def next_one(arrived: asyncio.Future[None]) -> None:
            if not arrived.cancelled() and arrived.exception() is None:  # else: closing
                self._bring_in_panes(slots[1:])

        slots[0].mount_soon().add_done_callback(next_one)

    def start_controller(self) -> None:
        from tm_tui.workbench.controller import ArmController

        self.controller = ArmController(
            self.session,
            port=self.port,
            baud=self.baud,
            spawn=self._spawn,
            sink=self.deliver,
            speedup=self.speedup,
        )
        self.session.attach(self.controller)
        self.controller.connect()

    def _spawn(self, fn: Callable[[], None]) -> None:
        """Run blocking serial work on a thread worker; the UI thread never waits on the port."""
        self.run_worker(fn, thread=True, group="arm", exit_on_error=False)

    def deliver(self, event: ArmEvent) -> None:
        """The controller's sink: a worker's result, as its typed message, to the UI thread
        (the session is only ever changed there); on the UI thread already, at once.

        From a worker this posts a message rather than calling ``call_from_thread``: posting
        is just as thread-safe and ordered, but never blocks, so a worker finishing a move
        after the user quit cannot hold the process open waiting for a loop that has ended.
        """
        if threading.get_ident() == self._thread_id:
            event.apply(self.session)
        else:
            self.post_message(message_for(event))

    # each applies its event to the session (workbench/events.py says how), on the UI thread

    @on(arm.ArmMoved)
    def _arm_moved(self, message: arm.ArmMoved) -> None:
        message.event.apply(self.session)  # Session.set_actual: the ghost, and a redraw

    @on(arm.ConnectionChanged)
    def _connection_changed(self, message: arm.ConnectionChanged) -> None:
        message.event.apply(self.session)

    @on(arm.ArmStateChanged)
    def _arm_state_changed(self, message: arm.ArmStateChanged) -> None:
        message.event.apply(self.session)

    @on(arm.Said)
    def _said(self, message: arm.Said) -> None:
        message.event.apply(self.session)

    @on(arm.JobFinished)
    def _job_finished(self, message: arm.JobFinished) -> None:
        message.event.apply(self.session)  # the callback that asked: done(result), failed(err)

    @on(arm.Progress)
    def _progress(self, message: arm.Progress) -> None:
        message.event.apply(self.session)

    async def action_quit(self) -> None:
        # every pane's unsaved work (program, D-H table): save, discard or keep for later
        from tm_tui.ui.widgets.unsaved_work import ask_each, unsaved_work_of

        ask_each(self, "quit", unsaved_work_of(self), self._quit)

    def _quit(self) -> None:
        if self.controller is not None:
            self.controller.close()
        self.session.end_program()  # unsaved work stays journaled, offered at the next start
        self.exit(0)

    def on_unmount(self) -> None:
        if self.controller is not None:
            self.controller.close()
        self.session.end_program()

    ASCII_KEYS = {"←": "<-", "→": "->", "↑": "up", "↓": "dn", "⏎": "enter"}

    def get_key_display(self, binding: Binding) -> str:
        text = super().get_key_display(binding)
        if self.ascii:
            for uni, plain in self.ASCII_KEYS.items():
                text = text.replace(uni, plain)
        return text

    # --- tabs ----------------------------------------------------------------------------------

    @property
    def active_tab(self) -> str:
        return self.query_one(ContentSwitcher).current or "command"

    def action_show_tab(self, tab: str) -> asyncio.Future[None] | None:
        """Show a pane and give it the focus before the next key is dispatched.

        The switch and the focus happen here, not later through the tab bar's message:
        the key typed after F2-F5 (held by ``KeysInOrder`` until this action is done) must
        find the new pane. A pane not mounted yet (an F-key right at start) is mounted now;
        the action then returns its mount, which Textual awaits before the next key.
        """
        slot = self.pane_slots.get(tab)
        mounting = slot.mounted() if slot is not None else None
        if mounting is not None and not mounting.done():
            return asyncio.ensure_future(self._show_when_mounted(mounting, tab))
        self._show(tab)
        return None

    async def _show_when_mounted(self, mounting: asyncio.Future[None], tab: str) -> None:
        await mounting
        self._show(tab)

    def _show(self, tab: str) -> None:
        self.query_one(ContentSwitcher).current = tab
        self.query_one(Tabs).active = f"tab-{tab}"  # its message finds the pane shown
        self._focus_tab(tab)

    def on_tabs_tab_activated(self, event: Tabs.TabActivated) -> None:
        # a click on a tab; an F-key has already switched, and a stale message from an
        # earlier F-key must not switch back
        tab = (event.tab.id or "tab-command").removeprefix("tab-")
        if event.tab.id != self.query_one(Tabs).active or tab == self.active_tab:
            return
        self.query_one(ContentSwitcher).current = tab
        self._focus_tab(tab)

    def _focus_tab(self, tab: str) -> None:
        """Focus the widget that takes the pane's keys, now (``Widget.focus`` waits a turn)."""
        pane = self.tab_widget(tab)
        if pane is None or not pane.is_attached:
            return
        target = getattr(pane, "keys_target", None)  # a pane may name it (Serial: its line)
        if target is None and pane.focusable:
            target = pane
        if target is None:
            # a pane that does not take focus itself: its first focusable child
            target = next((w for w in pane.query("*") if w.focusable), None)
        if target is not None:
            pane.screen.set_focus(target)

    def is_shown(self, widget: Widget) -> bool:
        """Is ``widget`` on the screen the user sees: the top screen, in the pane shown?"""
        try:
            if widget.screen is not self.screen:
                return False
        except NoScreen:
            return False
        shown = self.active_tab
        return all(
            node.id == shown
            for node in widget.ancestors_with_self
            if isinstance(node, Widget) and node.has_class("tab-pane")
        )

    async def run_action(
        self,
        action: str | ActionParseResult,
        default_namespace: DOMNode | None = None,
        namespaces: Mapping[str, DOMNode] | None = None,
    ) -> bool:
        """Every key's action goes through here: one of a pane that is not on screen (it
        could move the arm: go to a waypoint, implement, run) is refused, whatever the
        timing of the keys that led to it."""
        if isinstance(default_namespace, Widget) and not self.is_shown(default_namespace):
            self.log.warning(f"refused {action!r}: {default_namespace!r} is not on screen")
            return False
        return await super().run_action(action, default_namespace, namespaces)

    def tab_widget(self, tab: str) -> Widget | None:
        """The pane widget of a tab (mounted or about to be: a hidden pane not made yet is
        made now, for help, the palette or a restore that asks for it before it mounts)."""
        if tab == "command":
            return self.command_pane
        slot = self.pane_slots.get(tab)
        return slot.pane if slot is not None else None

    @property
    def panes(self) -> dict[str, Widget]:
        """The panes made so far, in tab order (one not made yet holds no work to ask about)."""
        made = {"command": self.command_pane}
        made.update((tab, slot.made) for tab, slot in self.pane_slots.items())
        return {tab: pane for tab, pane in made.items() if pane is not None}

    # --- everywhere ----------------------------------------------------------------------------

    def action_emergency_stop(self) -> None:
        """Esc. In a pane: the emergency stop (every waiting move dropped, sequences and the
        animation ended, live link off) and a half-typed value cancelled. In a dialog: the
        same stop if the arm is moving or a move is queued; otherwise it only closes the
        dialog, so closing help never turns the live link off behind the user's back."""
        if len(self.screen_stack) > 1:
            if self.session.anything_moving():
                self.session.emergency_stop()
            self.pop_screen()
            return
        self.session.emergency_stop()
        cancel = getattr(self.tab_widget(self.active_tab), "cancel_edit", None)
        if cancel is not None:
            cancel()

    def action_tip_path(self) -> None:
        self.session.cycle_tip_path()

    def action_tip_compare(self) -> None:
        self.session.toggle_tip_compare()

    def action_messages(self) -> None:
        from tm_tui.ui.widgets.message_history import MessageHistoryScreen

        if isinstance(self.screen, MessageHistoryScreen):
            self.pop_screen()
            return
        self.push_screen(MessageHistoryScreen(self.session.messages))

    def action_help(self) -> None:
        from tm_tui.ui.widgets.help import HelpScreen  # with the dialogs: not for the first frame

        if isinstance(self.screen, HelpScreen):
            self.pop_screen()
            return
        self.push_screen(HelpScreen(self.help_sections()))

    def action_pendant(self) -> None:
        from tm_tui.ui.widgets.pendant import open_pendant

        open_pendant(self, self.session.say)

    def help_sections(self) -> list[tuple[str, list]]:
        from tm_tui.ui.widgets.pendant_bindings import PENDANT_BINDINGS

        sections: list[tuple[str, list]] = [("Everywhere", [*self.BINDINGS, *_palette()])]
        for tab, title, _ in TABS:
            pane = self.tab_widget(tab)
            if pane is not None:
                sections.append((f"{title} pane", list(type(pane).BINDINGS)))
        sections.append(("Virtual pendant (F7)", PENDANT_BINDINGS))
        return sections

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        """The command palette: every key's action, the focused pane's first."""
        yield from super().get_system_commands(screen)
        for b in self.BINDINGS:
            if isinstance(b, Binding) and b.description:
                yield SystemCommand(
                    (b.tooltip or b.description).capitalize(),
                    _key_help(self, b),
                    partial(self.run_action, b.action),
                )
        for tab, title, _ in TABS:
            pane = self.tab_widget(tab)
            if pane is None:
                continue
            for b in type(pane).BINDINGS:
                if isinstance(b, Binding) and b.description:
                    yield SystemCommand(
                        f"{title}: {b.tooltip or b.description}",
                        _key_help(self, b),
                        partial(self._run_pane_action, tab, b.action),
                    )

    async def _run_pane_action(self, tab: str, action: str) -> None:
        pane = self.tab_widget(tab)
        if pane is not None:
            shown = self.action_show_tab(tab)
            if shown is not None:
                await shown
            await self.run_action(action, pane)


def _palette() -> list[Binding]:
    return [Binding("ctrl+p", "command_palette", "command palette: every action by name")]


def _key_help(app: App, binding: Binding) -> str:
    from tm_tui.ui.widgets.help import key_text

    return f"key: {key_text(app, binding)}"


def run_app(args: argparse.Namespace, profile: ArmProfile) -> int:
    """Start the app from ``tm-tui``'s parsed arguments (port, baud, ascii, program) and the
    profile ``cli.py`` loaded. Returns the exit code, never 0 after a crash (Textual shows the
    error and sets the return code). A program that will not open is a ``UsageError``, raised
    before the app starts."""
    from tm_tui.exit_codes import UsageError
    from tm_tui.ui.terminal import use_ascii

    app = TmTuiApp(
        profile=profile,
        port=getattr(args, "port", None),
        baud=getattr(args, "baud", None),
        ascii=use_ascii(
            bool(getattr(args, "ascii", False)), bool(getattr(args, "unicode", False)), os.environ
        ),
    )
    program = getattr(args, "program", None)
    if program:  # tm-tui FILE: that waypoint program, open from the start
        from tm_tui.core.errors import TmTuiError

        try:
            app.session.open_program(program)
        except (TmTuiError, OSError) as exc:
            raise UsageError(str(exc)) from None
        app.session.say(f"opened {program}: F4 shows its waypoints")
    app.run()
    # 1 after an unhandled exception (Textual has printed it), else what app.exit() was given
    return app.return_code or 0
