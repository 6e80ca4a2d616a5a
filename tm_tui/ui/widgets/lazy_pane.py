"""A pane that mounts just after the first frame, or at once when it is asked for sooner."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable

from textual.widget import Widget


class LazyPane(Widget):
    """Holds a hidden pane's place until it is mounted.

    Like Textual's ``Lazy`` the pane mounts after the first refresh, so the first frame comes
    sooner; unlike it, ``await slot.mounted()`` mounts it now: an F-key typed before then
    shows a pane that is there, and the key after it finds the pane's focus.
    """

    DEFAULT_CSS = "LazyPane { display: none; }"

    def __init__(self, pane: Widget) -> None:
        super().__init__()
        self.pane = pane
        self._mounting: asyncio.Future[None] | None = None

    async def mount_composed_widgets(self, widgets: list[Widget]) -> None:
        self.call_after_refresh(self._after_first_refresh)

    async def _after_first_refresh(self) -> None:
        await self.mounted()
        await self.remove()  # the place holder has done its work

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
