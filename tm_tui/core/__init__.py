"""Kinematics, steps, safety checks, programs and file formats.

numpy and the standard library only: this package must import without Textual or pyserial.
"""
