"""Command-line interface: `twistbeam --help` lists the commands."""

from __future__ import annotations

import importlib

# Command modules; each registers its commands on `app` / `validate_app` when imported.
COMMAND_MODULES = [
    "twistbeam.cli.section_cmd",
    "twistbeam.cli.reference_cmd",
]


def main() -> None:
    """Entry point of the `twistbeam` command."""
    from twistbeam.cli.app import app

    for name in COMMAND_MODULES:
        importlib.import_module(name)
    app()
