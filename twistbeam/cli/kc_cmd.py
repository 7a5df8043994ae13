"""`twistbeam kc`: run a K&C test of a lumped beam in a suspension and write curves and plots."""

from __future__ import annotations

import math
from pathlib import Path

import typer
from rich.table import Table

from twistbeam.cli.app import UserError, app, console, user_errors


def _load_inputs(beam: Path, suspension: Path | None):
    from pydantic import ValidationError

    from twistbeam.lumped.beam import LumpedBeam
    from twistbeam.suspension.template import TemplateError, baseline_template, load_template

    try:
        lb = LumpedBeam.load(beam)
    except FileNotFoundError:
        raise UserError(f"beam file {beam}: not found") from None
    except (ValidationError, ValueError) as e:
        raise UserError(f"beam file {beam}: {e}") from None
    try:
        tpl = load_template(suspension) if suspension else baseline_template()
    except TemplateError as e:
        raise UserError(str(e)) from None
    if abs(lb.length - tpl.beam_length) > 1e-6:
        raise UserError(f"beam file {beam}: length = {lb.length * 1e3:g} mm: rule 'equal to "
                        f"the suspension's beam_length = {tpl.beam_length * 1e3:g} mm' (identify "
                        "the beam with --suspension of that vehicle)")
    return lb, tpl


def metrics_table(title: str, metrics: dict[str, float]) -> Table:
    t = Table(title=title, header_style="bold")
    t.add_column("metric")
    t.add_column("value", justify="right")
    for k, v in metrics.items():
        t.add_row(k, f"{v:.5g}" if isinstance(v, float) else str(v))
    return t


@app.command()
@user_errors
def kc(
    beam: Path = typer.Option(..., "--beam", help="LumpedBeam JSON file"),
    suspension: Path | None = typer.Option(None, "--suspension",
                                           help="suspension template JSON (default baseline)"),
    test: str = typer.Option("opposite", "--test", help="opposite | parallel | lateral"),
    out: Path = typer.Option(Path("results/kc"), "-o", "--out", help="output folder"),
    stroke_mm: float = typer.Option(40.0, "--stroke", help="max stroke [mm]"),
    step_mm: float = typer.Option(2.0, "--step", help="stroke grid step [mm]"),
) -> None:
    """Run one K&C test; print the metrics; write CSV, JSON and PNG plots."""
    from twistbeam.suspension import kc as kcm
    from twistbeam.suspension.model import SuspensionModel
    from twistbeam.suspension.plots import plot_roll, plot_stroke

    if test not in ("opposite", "parallel", "lateral"):
        raise UserError(f"--test {test!r}: rule 'opposite, parallel or lateral'")
    try:
        settings = kcm.KCSettings(stroke_max=stroke_mm * 1e-3, stroke_step=step_mm * 1e-3)
    except ValueError as e:
        raise UserError(f"--stroke/--step: {e}") from None
    lb, tpl = _load_inputs(beam, suspension)
    try:
        model = SuspensionModel(tpl, lb, contact_drop=settings.contact_drop)
    except ValueError as e:
        raise UserError(str(e)) from None
    if test == "lateral":
        lat = kcm.lateral_force(model, settings)
        metrics = lat.metrics()
        paths = kcm.write_results(out, lateral=lat, metrics=metrics)
    else:
        fn = kcm.opposite_stroke if test == "opposite" else kcm.parallel_stroke
        res = fn(model, settings)
        metrics = res.kinematic_metrics()
        if test == "opposite":
            res.roll_stiffness_free_twist = kcm.roll_stiffness_free_twist(model, settings)
            k = res.roll_stiffness()
            metrics["roll_stiffness_Nm_per_deg"] = k * math.pi / 180
            metrics["roll_stiffness_free_twist_Nm_per_deg"] = (
                res.roll_stiffness_free_twist * math.pi / 180)
            metrics["roll_stiffness_beam_share_Nm_per_deg"] = (
                (k - res.roll_stiffness_free_twist) * math.pi / 180)
            paths = kcm.write_results(out, stroke=res, metrics=metrics)
            paths.append(plot_roll(res, out / "roll_moment.png"))
        else:
            paths = kcm.write_results(out, stroke=res, metrics=metrics)
        paths.append(plot_stroke(res, out / f"{test}_stroke.png"))
    metrics["beam_mass_kg"] = lb.mass
    console.print(metrics_table(f"K&C {test} test ({tpl.name})", metrics))
    for p in paths:
        console.print(f"wrote {p}")
