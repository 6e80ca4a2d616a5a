"""The Command pane (F2): jog the model arm, type a target, drive the live link."""
