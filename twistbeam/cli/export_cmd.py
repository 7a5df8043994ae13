"""`twistbeam export adm`: the lumped beam as an ADAMS/Solver dataset."""

from __future__ import annotations

from pathlib import Path

import typer

from twistbeam.cli.app import UserError, app, console, user_errors

export_app = typer.Typer(help="Export models to other tools.", no_args_is_help=True)
app.add_typer(export_app, name="export")


@export_app.command("adm")
@user_errors
def adm(
    beam: Path = typer.Option(..., "--beam", help="LumpedBeam JSON file"),
    out: Path = typer.Option(Path("results/model.adm"), "-o", "--out", help=".adm file"),
    origin_mm: str = typer.Option("0,0,0", "--origin",
                                  help="beam frame origin x,y,z [mm] in vehicle axes"),
) -> None:
    """Write the LumpedBeam as PARTs, MARKERs, JOINT/SPHERICAL, BUSHINGs, SFORCEs, SPLINEs."""
    from pydantic import ValidationError

    from twistbeam.export.adams import write_adm
    from twistbeam.lumped.beam import LumpedBeam

    try:
        origin = [float(v) * 1e-3 for v in origin_mm.split(",")]
    except ValueError:
        raise UserError(f"--origin {origin_mm!r}: rule 'three numbers x,y,z in mm'") from None
    if len(origin) != 3:
        raise UserError(f"--origin {origin_mm!r}: rule 'three numbers x,y,z in mm'")
    try:
        lb = LumpedBeam.load(beam)
    except FileNotFoundError:
        raise UserError(f"beam file {beam}: not found") from None
    except (ValidationError, ValueError) as e:
        raise UserError(f"beam file {beam}: {e}") from None
    console.print(f"wrote {write_adm(lb, out, origin)}")
