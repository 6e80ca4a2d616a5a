"""Keys are handled one at a time, in the order typed.

Textual hands a key to the focused widget by posting it to that widget's queue; the key then
bubbles up, widget by widget, and the app's own (non-priority) bindings run when it arrives
back at the app, resolved against whatever has the focus *then*. Two keys that arrive in one
read (normal over a laggy SSH link) are both posted before the first has been handled: after
``F4 a`` the ``a`` is already on its way to the Command pane when F4 switches to the Waypoints
pane; after ``a F2`` the Waypoints ``a`` comes back to the app after F2 moved the focus, and
runs the Command pane's binding.

``KeysInOrder`` (mixed into the app) holds every key until the one before it has been handled
all the way: behind each key it posts a ``KeyHandled`` marker to the same widget. Queues are
first in, first out and the marker bubbles like the key, so it reaches the app after the key
has been handled (or stopped) at every level. Only then is the next key dispatched, to the
focus that the keys before it left behind.
"""

from __future__ import annotations

import weakref
from collections import deque

from textual import events
from textual.app import App
from textual.message import Message
from textual.message_pump import MessagePump


class KeyHandled(Message):
    """Follows a key up the DOM: when the app gets it, the key has been handled."""

    def __init__(self, flight: int) -> None:
        super().__init__()
        self.flight = flight


class KeysInOrder(App):
    """An app that dispatches the next key only after the previous one has been handled."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._held_keys: deque[events.Key] = deque()
        # the widget the key in flight went to, while its marker is on the way up
        self._key_in_flight: MessagePump | None = None
        self._flight = 0  # numbers the markers: a late one never releases a newer key

    async def on_event(self, event: events.Event) -> None:
        if not isinstance(event, events.Key) or event.is_forwarded:
            await super().on_event(event)
            return
        self._held_keys.append(event)
        in_flight = self._key_in_flight
        if in_flight is not None and in_flight.is_attached:
            return  # its marker releases this key
        # nothing in flight, or the widget went away with its marker (a dialog that closed)
        await self._dispatch_held_keys()

    async def _dispatch_held_keys(self) -> None:
        self._key_in_flight = None
        while self._held_keys:
            key = self._held_keys.popleft()
            target = self.focused or self.screen  # where Textual forwards a key
            await super().on_event(key)  # priority bindings run here, at once
            if key.is_forwarded and self._follow(target):
                return  # the marker releases the next key

    def _follow(self, target: MessagePump) -> bool:
        """Post the marker behind the key; False if it could not go (the key is done)."""
        self._flight += 1
        marker = KeyHandled(self._flight)
        if not target.post_message(marker):
            return False
        self._key_in_flight = target
        # a widget removed with the marker in its queue drops it: its collection then
        # releases the next key too, so a closing dialog can never leave keys waiting
        weakref.finalize(marker, self.call_later, self._release, self._flight).atexit = False
        return True

    async def _release(self, flight: int) -> None:
        if self._key_in_flight is not None and flight == self._flight:
            await self._dispatch_held_keys()

    async def on_key_handled(self, message: KeyHandled) -> None:
        message.stop()
        await self._release(message.flight)
