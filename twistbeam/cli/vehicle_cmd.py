"""`twistbeam vehicle new` (hardpoints + properties -> vehicle file), `twistbeam vehicle show`,
and `resolve_vehicle`, the `--suspension FILE` loader shared by the other commands."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

from twistbeam.cli.app import UserError, app, console, user_errors

if TYPE_CHECKING:
    from twistbeam.design import Template
    from twistbeam.suspension.template import SuspensionTemplate

vehicle_app = typer.Typer(help="Vehicle files: build one from a hardpoint table, show one.",
                          no_args_is_help=True)
app.add_typer(vehicle_app, name="vehicle")

SUSPENSION_HELP = ("vehicle file (suspension template JSON/TOML; default: the shipped baseline "
                   "car). Sets the beam length and placement.")


def resolve_vehicle(path: Path | None) -> SuspensionTemplate:
    """The vehicle of `--suspension FILE` (checked: `twistbeam.vehicle.check_vehicle`), or the
    shipped baseline. Bad files raise `UserError` (one line, exit status 2)."""
    from twistbeam.suspension.template import TemplateError, baseline_template
    from twistbeam.vehicle import load_vehicle

    try:
        return load_vehicle(path) if path is not None else baseline_template()
    except TemplateError as e:
        raise UserError(str(e)) from None


def resolve_beam(path: Path | None) -> tuple[SuspensionTemplate, Template]:
    """(vehicle, its beam geometry) for `--suspension FILE`."""
    t = resolve_vehicle(path)
    return t, t.beam_template()
