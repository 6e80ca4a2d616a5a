"""The Waypoints pane's mixins say what they need from the pane: ``ArmRuns`` (runs on the
arm), ``ProgramFiles`` (files and journals) and ``ProgramAnimation`` (the animation) declare
every pane attribute and method they use at the top of the class, and the pane's ``__init__``
sets each declared attribute, so none is created on the fly by a method that happens to run
first."""

import ast
import inspect
import textwrap

import pytest

from tm_tui.ui.waypoints.animation import ProgramAnimation
from tm_tui.ui.waypoints.files import ProgramFiles
from tm_tui.ui.waypoints.pane import WaypointsPane
from tm_tui.ui.waypoints.runs import ArmRuns

MIXINS = [ArmRuns, ProgramFiles, ProgramAnimation]


def _class_node(cls) -> ast.ClassDef:
    return ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0]


def declared(cls) -> tuple[set[str], set[str]]:
    """(attributes annotated in the class body, methods stubbed under TYPE_CHECKING)."""
    node = _class_node(cls)
    attributes = {
        n.target.id
        for n in node.body
        if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)
    }
    stubs = {
        f.name
        for n in node.body
        if isinstance(n, ast.If) and ast.unparse(n.test) == "TYPE_CHECKING"
        for f in n.body
        if isinstance(f, ast.FunctionDef)
    }
    return attributes, stubs


def used(cls) -> tuple[set[str], set[str]]:
    """(every ``self.x`` the class's own methods read or write, the ones they write)."""
    node = _class_node(cls)
    reads, writes = set(), set()
    for n in ast.walk(node):
        if isinstance(n, ast.Attribute) and isinstance(n.value, ast.Name) and n.value.id == "self":
            (writes if isinstance(n.ctx, ast.Store) else reads).add(n.attr)
    return reads | writes, writes


@pytest.mark.parametrize("mixin", MIXINS, ids=lambda c: c.__name__)
def test_a_mixin_uses_only_what_it_has_or_declares(mixin):
    attributes, stubs = declared(mixin)
    own = {n for n, v in vars(mixin).items() if callable(v)}
    everything, writes = used(mixin)
    assert everything - own - attributes - stubs == set(), "used but not declared"
    assert writes - attributes == set(), "state a mixin creates must be declared too"


@pytest.mark.parametrize("mixin", MIXINS, ids=lambda c: c.__name__)
def test_the_pane_provides_what_each_mixin_declares(mixin):
    attributes, stubs = declared(mixin)
    pane = WaypointsPane()
    for name in sorted(attributes - {"app"}):  # app: Textual's, once the pane is mounted
        assert name in vars(pane), f"WaypointsPane.__init__ does not set {name}"
    assert isinstance(inspect.getattr_static(WaypointsPane, "app"), property)
    for name in sorted(stubs):
        # the pane, another of its mixins or Textual's Widget defines it; never the mixin itself
        owner = next((k for k in WaypointsPane.__mro__ if name in vars(k)), None)
        assert owner is not None and owner is not mixin, name
        method = inspect.getattr_static(WaypointsPane, name)
        assert callable(method) or isinstance(method, property), name
