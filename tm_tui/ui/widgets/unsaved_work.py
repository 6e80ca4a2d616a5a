"""The questions about work that is not saved, for every kind of document a pane holds.

A pane with a document (the Waypoints pane's program, D-H Assist's table) describes it as an
``UnsavedWork`` from its ``unsaved_work()``; quitting asks about each in turn
(``ask_each``), opening another document asks about the one open (``ask_unsaved``). A save
that finds its file changed on disk since asks ``ask_stale``. The dialogs are the shared
``ConfirmScreen``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class UnsavedWork:
    """One document with unsaved changes, and what the panes do with it."""

    what: str  # "the program pick.toml", "the untitled D-H table"
    tab: str  # the pane that holds it, shown while asking
    save: Callable[[Callable[[], None]], None]  # save, then call the argument (or not: cancel)
    discard: Callable[[], None]  # throw the changes away (its journal goes)


def unsaved_work_of(app) -> list[UnsavedWork]:
    """Every document with unsaved changes in the app's panes, in tab order."""
    found = []
    for pane in getattr(app, "panes", {}).values():
        ask = getattr(pane, "unsaved_work", None)
        work = ask() if ask is not None else None
        if work is not None:
            found.append(work)
    return found


def ask_unsaved(
    app, doing: str, work: UnsavedWork, then: Callable[[], None], *, keep: bool = False
) -> None:
    """Ask what to do with ``work`` before ``doing``: save (then go on), discard it, keep it
    for later (its journal stays: offered again at the next start), or cancel (Esc)."""
    from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

    choices = [Choice("s", "save", "save"), Choice("d", "discard the changes", "discard")]
    if keep:
        choices.append(Choice("k", "keep them for next time", "keep"))

    def answered(answer: str | None) -> None:
        if answer == "save":
            work.save(then)
        elif answer == "discard":
            work.discard()
            then()
        elif answer == "keep":
            then()

    show = getattr(app, "action_show_tab", None)
    if show is not None and getattr(app, "active_tab", work.tab) != work.tab:
        show(work.tab)
    app.push_screen(
        ConfirmScreen(
            f"Unsaved changes to {work.what}",
            f"Before you {doing}: save them, or throw them away?",
            choices,
        ),
        answered,
    )


def ask_each(
    app, doing: str, works: Sequence[UnsavedWork], then: Callable[[], None], *, keep: bool = True
) -> None:
    """Ask about each piece of unsaved work in turn, then ``then()``; a cancel stops there."""
    if not works:
        then()
        return
    first, rest = works[0], list(works[1:])
    ask_unsaved(app, doing, first, lambda: ask_each(app, doing, rest, then, keep=keep), keep=keep)


def ask_stale(
    app,
    problem: str,
    *,
    overwrite: Callable[[], None],
    save_as: Callable[[], None],
    reload: Callable[[], None],
    cancelled: Callable[[], None],
) -> None:
    """The file changed on disk since this session read or wrote it: overwrite it, save under
    another name, or reload it keeping this session's version as a recoverable journal. Esc
    writes nothing."""
    from tm_tui.ui.widgets.dialogs import Choice, ConfirmScreen

    actions = {"overwrite": overwrite, "save_as": save_as, "reload": reload}
    app.push_screen(
        ConfirmScreen(
            "The file changed on disk",
            f"{problem}. Saving now would throw those changes away.",
            [
                Choice("o", "overwrite it", "overwrite"),
                Choice("a", "save as another file", "save_as"),
                Choice("r", "reload it (yours kept for recovery)", "reload"),
            ],
        ),
        lambda answer: actions.get(answer or "", cancelled)(),
    )
