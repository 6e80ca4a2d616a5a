"""The undo history both editors share: random edit/undo/redo runs against a timeline model."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tm_tui.core.history import Step, UndoStack


class Timeline:
    """What a user expects of undo: a line of document states and where they are on it."""

    def __init__(self, start: int, limit: int | None):
        self.states = [start]
        self.labels = [""]  # the label of the step that led to each state
        self.groups: list[object] = [None]  # the group that step may still grow by
        self.pos = 0
        self.limit = limit

    def edit(self, value: int, label: str, group: object) -> None:
        del self.states[self.pos + 1 :], self.labels[self.pos + 1 :], self.groups[self.pos + 1 :]
        if group is not None and self.pos > 0 and self.groups[self.pos] == group:
            self.states[self.pos], self.labels[self.pos] = value, label
            return
        self.states.append(value)
        self.labels.append(label)
        self.groups.append(group)
        self.pos += 1
        if self.limit is not None and self.pos > self.limit:  # the oldest state is forgotten
            del self.states[0], self.labels[0], self.groups[0]
            self.pos -= 1


EDITS = st.lists(
    st.one_of(
        st.tuples(st.just("edit"), st.integers(0, 99), st.sampled_from([None, "a", "b"])),
        st.just(("undo",)),
        st.just(("redo",)),
    ),
    max_size=60,
)


@given(EDITS, st.sampled_from([None, 1, 2, 3, 5]))
def test_random_edits_undos_and_redos_walk_the_timeline(ops, limit):
    stack: UndoStack[Step[int]] = UndoStack(limit)
    model = Timeline(0, limit)
    doc = 0  # the document, changed only as an editor would from what the stack returns
    for op in ops:
        if op[0] == "edit":
            _, value, group = op
            stack.push(Step(f"set {value}", doc, value), group=group)
            model.edit(value, f"set {value}", group)
            doc = value
        elif op[0] == "undo":
            step = stack.undo()
            if model.pos == 0:
                assert step is None
            else:
                assert step.before == model.states[model.pos - 1]
                assert step.after == model.states[model.pos]
                model.pos -= 1
                doc = step.before
        else:
            step = stack.redo()
            if model.pos == len(model.states) - 1:
                assert step is None
            else:
                model.pos += 1
                model.groups[model.pos] = None  # a redone step does not grow any more
                assert step.after == model.states[model.pos]
                doc = step.after
        assert doc == model.states[model.pos]
        assert stack.can_undo == (model.pos > 0)
        assert stack.can_redo == (model.pos < len(model.states) - 1)
        assert stack.undo_label == (model.labels[model.pos] if model.pos > 0 else None)
        assert stack.redo_label == (
            model.labels[model.pos + 1] if model.pos < len(model.states) - 1 else None
        )
        assert len(stack.done) == model.pos
        assert len(stack.undone) == len(model.states) - 1 - model.pos


def test_a_run_of_one_group_undoes_as_one_step_with_the_newest_label():
    stack: UndoStack[Step[int]] = UndoStack()
    stack.push(Step("nudge to 1", 0, 1), group="q1")
    stack.push(Step("nudge to 2", 1, 2), group="q1")
    stack.push(Step("nudge to 3", 2, 3), group="q1")
    assert stack.undo_label == "nudge to 3"
    assert stack.undo() == Step("nudge to 3", 0, 3)
    assert not stack.can_undo


def test_a_new_edit_forgets_what_was_undone_and_the_limit_forgets_the_oldest():
    stack: UndoStack[Step[int]] = UndoStack(limit=2)
    for v in (1, 2, 3):
        stack.push(Step(f"set {v}", v - 1, v))
    assert [s.label for s in stack.done] == ["set 2", "set 3"]
    stack.undo()
    stack.push(Step("set 9", 2, 9))
    assert not stack.can_redo and stack.undo_label == "set 9"


def test_a_limit_below_one_is_refused():
    with pytest.raises(ValueError, match="at least 1"):
        UndoStack(0)
