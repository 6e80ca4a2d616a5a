"""tm-tui: a terminal workbench for the Microbot TeachMover and for D-H modelling."""

__version__ = "0.1.0"
