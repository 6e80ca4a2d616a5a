"""The TeachMover wire protocol and the serial link (pyserial). No Textual here.

- ``commands``: the exact bytes of the ten commands, ``QWriteRecord``, and the strict reply parser.
- ``link``: one serial port (or pyserial URL), exclusively, one command in flight at a time.
- ``operations``: what the app does with an arm (read, move, run a sequence, download, ...),
  every move checked by a safety hook before a byte is sent.
"""
