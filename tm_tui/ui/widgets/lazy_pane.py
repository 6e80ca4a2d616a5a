"""A pane that is made and mounts just after the first frame, or at once when it is asked for
sooner."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Callable

from textual.widget import Widget


class LazyPane(Widget):
    """Holds a hidden pane's place until it is mounted.

    Like Textual's ``Lazy`` the pane mounts after the first frame (``mount_soon``), so that
    frame comes sooner; unlike it, ``await slot.mounted()`` mounts it now: an F-key typed
    before then shows a pane that is there, and the key after it finds the pane's focus. It
    takes a factory, not the pane, so the pane's modules are imported only when it is made,
    after the first frame (or when ``pane`` is first asked for).
    """

    DEFAULT_CSS = "LazyPane { display: none; }"

    def __init__(self, make: Callable[[], Widget]) -> None:
        super().__init__()
        self._make = make
        self._pane: Widget | None = None
        self._mounting: asyncio.Future[None] | None = None

    @property
    def pane(self) -> Widget:
        """The pane, made at the first call (it mounts only through ``mounted``)."""
        if self._pane is None:
            self._pane = self._make()
        return self._pane

    @property
    def made(self) -> Widget | None:
        """The pane if it has been made, without making it."""
        return self._pane

    def mount_soon(self) -> asyncio.Future[None]:
        """Mount the pane at this slot's next turn (the app calls it once its first frame is
        out), then leave: the place holder has done its work. Done when the pane is in."""
        arrived = asyncio.get_running_loop().create_future()
        self.call_later(self._mount_and_leave, arrived)
        return arrived

    async def _mount_and_leave(self, arrived: asyncio.Future[None]) -> None:
        await self.mounted()
        arrived.set_result(None)
        await self.remove()

    def mounted(self) -> asyncio.Future[None]:
        """The pane's mount (started at the first call); await it to have the pane."""
        if self._mounting is None:
            parent = self.parent
            if not isinstance(parent, Widget):  # not composed yet: nothing to mount into
                done = asyncio.get_running_loop().create_future()
                done.set_result(None)
                return done
            # mount() starts the pane now (its on_mount hooks in at once); the future
            # lets several callers wait for the same mount
            self._mounting = asyncio.ensure_future(_wait(parent.mount(self.pane, after=self)))
        return self._mounting


async def _wait(mount: Awaitable[object]) -> None:
    await mount
