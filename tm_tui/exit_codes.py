"""The exit codes of ``tm-tui`` and its subcommands, and the error that means exit code 2.

A leaf module (it imports nothing from tm_tui), so the command line, the subcommands and the app
can all use it without importing each other.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_FAILED = 1  # an operation failed: a safety check, the arm refused, a port will not open
EXIT_USAGE = 2  # bad arguments or a bad file: the message says which and why
EXIT_UNREACHABLE = 3  # ik: no joint solution places the tip there
EXIT_STOPPED = 130  # stopped by Ctrl-C, as the shell reports an interrupted command


class UsageError(Exception):
    """Bad arguments or a bad file found after argparse: the command line prints the command's
    usage line and the message, and exits with ``EXIT_USAGE``."""
