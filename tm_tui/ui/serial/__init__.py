"""The Serial pane (F5): a console to the arm. ``pane.py`` the pane, ``view.py`` its scrollback,
``log.py`` what was sent and heard (decoded), ``commands.py`` what a typed command does (checked
before it goes out), ``dialogs.py`` the port picker and its questions."""
