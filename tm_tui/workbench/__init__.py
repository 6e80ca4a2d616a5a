"""The live session, without Textual: what the panes observe and change.

- ``session``: the one source of truth (model arm, target, step, live link, connection, the
  open program); observers hear which topics changed.
- ``controller``: the session's way to the arm, real or virtual; ``lane``: its one worker
  lane (one serial exchange at a time, a new jog replaces a waiting one); ``events``: the
  typed results its worker hands back (``ArmMoved``, ``JobFinished``, ...).
- ``playback``: where an animated program run is at each moment.
- ``message_log``: the status lines the user was told, for the message history.
"""
