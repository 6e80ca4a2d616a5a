"""The D-H Assist pane (F3): build or edit a D-H table, see its frames, export it."""
