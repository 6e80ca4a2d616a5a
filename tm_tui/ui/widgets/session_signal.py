"""Session changes reach widgets through one Textual ``Signal`` the app owns.

The session (Textual-free) has plain observers; the app gives it exactly one, which publishes
the changed topics on ``app.session_changed``. A widget subscribes in ``on_mount`` with
``on_session_change(self, callback)`` and never unsubscribes by hand: the signal drops a node
that is no longer mounted, so a removed widget is not called again and keeps nothing alive.
"""

from __future__ import annotations

from collections.abc import Callable

from textual.app import App
from textual.signal import Signal
from textual.widget import Widget

from tm_tui.workbench.session import Session

Topics = frozenset[str]


def session_signal(app: App, session: Session) -> Signal[Topics]:
    """The app's signal, fed by the session's one observer."""
    signal: Signal[Topics] = Signal(app, "session-changed")
    session.subscribe(signal.publish)
    return signal


def on_session_change(widget: Widget, callback: Callable[[Topics], None]) -> None:
    """Call ``callback(topics)`` after every session change until ``widget`` is unmounted.

    At once, not a message later (``immediate``): a jog's redraw is in the frame the key
    caused. The signal would only log a callback's error; it is raised on the app instead,
    so a widget's bug stays as loud as it was (a test sees it)."""
    app = widget.app

    def call(topics: Topics) -> None:
        try:
            callback(topics)
        except Exception as exc:
            app.call_next(_raise, exc)

    app.session_changed.subscribe(widget, call, immediate=True)  # type: ignore[attr-defined]


def _raise(exc: Exception) -> None:
    raise exc
