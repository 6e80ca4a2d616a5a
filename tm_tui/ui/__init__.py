"""The Textual app. ``app.py`` builds the screen (``header.py`` above, four panes, the key
footer) and ``keys.py`` keeps keys in the order typed; ``bindings.py`` holds the keys that work
everywhere. Each pane has a folder (``command/``, ``dh/``, ``waypoints/``, ``serial/``) with its
``pane.py`` and its key table ``bindings.py``; what more than one pane uses is in ``widgets/``.

The panes never import one another and widgets import no pane (the layering contract in
pyproject.toml, run by tests/test_layers.py). The live session they show is ``tm_tui.workbench``.
"""
