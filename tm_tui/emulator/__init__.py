"""A virtual TeachMover that speaks the protocol on a pty or TCP port. No Textual here.

``VirtualTeachMover`` is the state machine (usable without any port); ``start_virtual_arm`` serves
one on a new pseudo-terminal in a background thread and returns a ``VirtualArmServer`` whose
``.port`` any serial program can open.
"""

from tm_tui.emulator.arm import Motion, VirtualTeachMover
from tm_tui.emulator.server import VirtualArmServer, start_virtual_arm

__all__ = ["Motion", "VirtualArmServer", "VirtualTeachMover", "start_virtual_arm"]
