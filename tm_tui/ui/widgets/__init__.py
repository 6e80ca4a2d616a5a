"""What more than one pane uses: the projected views and their braille canvas, the arm's scene,
the dialogs (ask, confirm, path, recovery) and the questions about unsaved work, the prompt
widget, help (F1), the message history, the key footer and the lazily built pane."""
