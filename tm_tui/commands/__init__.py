"""Headless subcommands of ``tm-tui`` (one module each)."""
