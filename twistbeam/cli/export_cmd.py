"""`twistbeam export adm`: the lumped beam as an ADAMS/Solver dataset."""

from __future__ import annotations

from pathlib import Path

import typer

from twistbeam.cli.app import UserError, app, console, user_errors

export_app = typer.Typer(help="Export the lumped model to other tools.", no_args_is_help=True)
app.add_typer(export_app, name="export")


@export_app.command("adm")
@user_errors
def export_adm(
    beam: Path = typer.Option(..., "--beam", help="LumpedBeam JSON (twistbeam identify)"),
    out: Path = typer.Option(Path("results/twistbeam.adm"), "-o", "--out", help=".adm file"),
    origin_mm: str | None = typer.Option(
        None, "--origin-mm",
        help="model-frame position of the beam frame origin (virtual-apex line at mid-length) "
        "[mm]; default: the vehicle's beam_origin (baseline vehicle of docs/conventions.md "
        "§4: 150,0,0)"),
    suspension: Path | None = typer.Option(
        None, "--suspension", help="vehicle file: places the beam at its beam_origin and "
        "checks the beam length (default: the shipped baseline car)"),
) -> None:
    """Write the LumpedBeam as ADAMS .adm: a part per link; per hinge a twist spline +
    SFORCE, and either a spherical joint + bushing (bending springs; ball-joint hinges) or a
    6x6 FIELD (shear, axial on the centroid line, bending; hinges with translational
    springs)."""
    from pydantic import ValidationError

    from twistbeam.cli.vehicle_cmd import resolve_vehicle
    from twistbeam.export.adams import write_adm
    from twistbeam.lumped.beam import LumpedBeam

    vehicle = resolve_vehicle(suspension)
    if origin_mm is None:
        origin = list(vehicle.beam_origin)
    else:
        try:
            origin = [float(v) * 1e-3 for v in origin_mm.split(",")]
        except ValueError:
            raise UserError(f"--origin-mm = {origin_mm!r}: rule 'three numbers x,y,z in mm'"
                            ) from None
        if len(origin) != 3:
            raise UserError(f"--origin-mm = {origin_mm!r}: rule 'three numbers x,y,z in mm'")
    from twistbeam.io import format_validation_error

    try:
        lb = LumpedBeam.load(beam)
    except ValidationError as e:
        msg = format_validation_error(f"{beam}: not a valid LumpedBeam file", e)
        raise UserError(msg) from None
    except (OSError, ValueError) as e:
        raise UserError(f"{beam}: not a valid LumpedBeam file: {e}") from None
    if abs(lb.length - vehicle.beam_length) > 1e-6:
        raise UserError(f"{beam}: length = {lb.length * 1e3:g} mm: rule 'equal to vehicle "
                        f"{vehicle.name!r} beam_length = {vehicle.beam_length * 1e3:g} mm' "
                        "(identify it with --suspension of that vehicle)")
    path = write_adm(lb, out, origin=(origin[0], origin[1], origin[2]))
    console.print(f"{lb.n} parts, {lb.n - 1} hinges, {lb.mass:.3f} kg: {path}")


@export_app.command("suspension")
@user_errors
def export_suspension(
    beam: Path = typer.Option(..., "--beam", help="LumpedBeam JSON (twistbeam identify)"),
    suspension: Path | None = typer.Option(None, "--suspension",
                                           help="suspension/vehicle JSON (default baseline)"),
    out: Path = typer.Option(Path("results/twistbeam_suspension.adm"), "-o", "--out",
                             help=".adm file (the .acf is written beside it)"),
) -> None:
    """Write the whole suspension with the beam as ADAMS .adm (arms, welds, pivot bushings,
    coil springs, the rig's motions and forces, requests) and an .acf running the rig suite."""
    from pydantic import ValidationError

    from twistbeam.export.adams_suspension import write_suspension_adm
    from twistbeam.io import format_validation_error
    from twistbeam.lumped.beam import LumpedBeam
    from twistbeam.suspension.template import TemplateError, baseline_template, load_template

    try:
        lb = LumpedBeam.load(beam)
    except ValidationError as e:
        raise UserError(format_validation_error(f"{beam}: not a valid LumpedBeam file",
                                                e)) from None
    except (OSError, ValueError) as e:
        raise UserError(f"{beam}: not a valid LumpedBeam file: {e}") from None
    try:
        tpl = load_template(suspension) if suspension else baseline_template()
        adm, acf = write_suspension_adm(lb, tpl, out)
    except (TemplateError, ValueError) as e:
        raise UserError(str(e)) from None
    console.print(f"{lb.n} beam parts + 2 arms, {tpl.name}: {adm}, {acf}")
