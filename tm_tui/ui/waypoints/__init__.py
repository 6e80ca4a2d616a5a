"""The Waypoints pane (F4): a program's rows in a grid, its chart, animation and runs on the
arm (``runs.py``), and its files (``files.py``: open, save, save as)."""
