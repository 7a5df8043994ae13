"""`twistbeam vehicle new` (hardpoints + properties -> vehicle file), `twistbeam vehicle show`,
and `resolve_vehicle`, the `--suspension FILE` loader shared by the other commands."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import typer

from twistbeam.cli.app import UserError, app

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


SURROGATE_HELP = ("surrogate file for --beam-model surrogate (default: the vehicle file's "
                  "sibling <stem>.surrogate.json if present, else the shipped baseline "
                  "surrogate); refused if trained for another beam")


def default_surrogate(suspension: Path | None) -> Path | None:
    """The surrogate that goes with a vehicle file: `<stem>.surrogate.json` beside it (the
    shipped vehicles have one), else None (the shipped baseline surrogate)."""
    if suspension is None:
        return None
    p = suspension.with_name(suspension.stem + ".surrogate.json")
    return p if p.exists() else None


@dataclass(frozen=True)
class VehicleModels:
    """A checked vehicle and what the pipeline binds to it: its beam geometry, and the
    surrogate file to use (None: the shipped one)."""

    vehicle: SuspensionTemplate
    beam: Template
    vehicle_file: Path | None
    surrogate_file: Path | None

    @property
    def kc_vehicle(self) -> SuspensionTemplate | None:
        """The SuspensionTemplate for the K&C model (None = the shipped baseline)."""
        return self.vehicle if self.vehicle_file is not None else None

    def beam_factory(self, name: str):
        """The named beam-model factory bound to this vehicle's beam."""
        from twistbeam.optimise.models import beam_model_factory

        if self.vehicle_file is None and self.surrogate_file is None:
            return beam_model_factory(name)
        return beam_model_factory(
            name, template=self.beam,
            surrogate_file=self.surrogate_file if name == "surrogate" else None,
            vehicle=f"vehicle '{self.vehicle.name}'", vehicle_file=self.vehicle_file)

    def surrogate(self):
        """The surrogate for this vehicle, checked against its beam (`UserError` if refused)."""
        from twistbeam.surrogate.model import Surrogate, SurrogateError, load_shipped

        try:
            sur = (Surrogate.load(self.surrogate_file) if self.surrogate_file is not None
                   else load_shipped())
            sur.check_beam(self.beam, f"vehicle '{self.vehicle.name}'", self.vehicle_file)
        except SurrogateError as e:
            raise UserError(str(e)) from None
        return sur


def vehicle_models(suspension: Path | None, surrogate: Path | None = None) -> VehicleModels:
    """Resolve `--suspension` and `--surrogate` once, before any work."""
    t = resolve_vehicle(suspension)
    if surrogate is not None and not surrogate.exists():
        raise UserError(f"--surrogate {surrogate}: file not found")
    return VehicleModels(t, t.beam_template(), suspension,
                         surrogate if surrogate is not None else default_surrogate(suspension))
