"""`twistbeam fe` (run the virtual tests of a design) and `twistbeam validate fe`."""

from __future__ import annotations

from pathlib import Path

import typer

from twistbeam.cli.app import UserError, app, console, resolve_design, user_errors, validate_app
from twistbeam.cli.vehicle_cmd import SUSPENSION_HELP, resolve_beam


def _settings(settings_file: Path | None, end_condition: str | None, coarse: bool):
    from pydantic import ValidationError

    from twistbeam.fe.settings import FESettings, MeshSpec

    try:
        s = (FESettings.model_validate_json(settings_file.read_text()) if settings_file
             else FESettings())
        if end_condition:
            s = s.model_copy(update={"end_condition": end_condition})
            FESettings.model_validate(s.model_dump())
        if coarse:
            s = s.model_copy(update={"mesh": MeshSpec(n_links=12)})
    except ValidationError as e:
        raise UserError(f"FE settings: {e}") from None
    except OSError as e:
        raise UserError(f"{settings_file}: cannot read ({e.strerror})") from None
    return s


@app.command("fe")
@user_errors
def fe(
    design: Path | None = typer.Option(None, "--design", help="design file (.json / .toml)"),
    normalised: str | None = typer.Option(None, "--normalised", help="normalised a,b,c,d"),
    settings: Path | None = typer.Option(None, "--settings", help="FESettings JSON file"),
    end_condition: str | None = typer.Option(
        None, "--end-condition", help="floating | axially_free | axially_fixed"),
    processes: int = typer.Option(2, "--processes", "-j", help="parallel worker processes"),
    linear: bool = typer.Option(False, "--linear", help="small-displacement run"),
    out: Path = typer.Option(Path("results/fe"), "-o", "--out", help="output folder"),
    vtk: bool = typer.Option(False, "--vtk", help="write VTK files of every step"),
    suspension: Path | None = typer.Option(None, "--suspension", help=SUSPENSION_HELP),
) -> None:
    """Run the five FE virtual tests of a design (cached) and save results, plot and VTK; the
    beam spans the vehicle's beam length."""
    from twistbeam.fe import FEConvergenceError, run_virtual_tests
    from twistbeam.fe.output import end_twist, plot_moment_angle, write_vtk_steps

    d = resolve_design(design, normalised)
    s = _settings(settings, end_condition, False)
    vehicle, beam = resolve_beam(suspension)
    console.print(f"vehicle {vehicle.name!r}: beam length {beam.length * 1e3:g} mm")
    try:
        res = run_virtual_tests(d, s, processes=processes, linear=linear, progress=True,
                                template=beam)
    except FEConvergenceError as e:
        raise UserError(f"{e} (partial result saved to {e.partial_path})") from None
    for name, r in res.items():
        r.save(out / name)
        console.print(f"{name}: {len(r.load)} states, max load {r.load.max():.6g} "
                      f"{r.info.get('load_unit', '')}, solve {r.wall_time:.1f} s")
    tw = res.get("twist")
    if tw is not None:
        lin = None if linear else run_virtual_tests(d, s, tests=["twist"], linear=True,
                                                    template=beam)["twist"]
        plot_moment_angle(tw, lin, out / "moment_angle.png")
        import numpy as np

        console.print(f"twist: {np.degrees(end_twist(tw)[-1]):.2f} deg at {tw.load[-1]:.2f} N m")
    if vtk:
        n = sum(len(write_vtk_steps(r, out / "vtk")) for r in res.values())
        console.print(f"VTK: {n} files in {out / 'vtk'}")
    console.print(f"results: {out}")


@validate_app.command("fe")
@user_errors
def validate_fe(
    design: Path | None = typer.Option(None, "--design", help="design file (.json / .toml)"),
    normalised: str | None = typer.Option(None, "--normalised", help="normalised a,b,c,d"),
    settings: Path | None = typer.Option(None, "--settings", help="FESettings JSON file"),
    out: Path = typer.Option(Path("results/validate-fe"), "-o", "--out", help="report folder"),
    convergence: bool = typer.Option(True, "--convergence/--no-convergence",
                                     help="include the mesh convergence study (d)"),
    coarse: bool = typer.Option(False, "--coarse", help="quick look on a 12-link mesh"),
    vtk: bool = typer.Option(False, "--vtk", help="also write VTK files of every step"),
) -> None:
    """Validate the FE virtual tests: closed forms (a)-(c), mesh convergence (d), CalculiX (e)."""
    from twistbeam.fe.validate import validate

    d = resolve_design(design, normalised)
    s = _settings(settings, None, coarse)
    figs = validate(d, out, s, convergence=convergence, vtk=vtk)
    console.print((out / "report.md").read_text())
    console.print(f"report: {out / 'report.md'} ({figs['wall_time_s']:.0f} s)")
