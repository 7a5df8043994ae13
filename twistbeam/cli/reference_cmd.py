"""`twistbeam validate suspension`: lumped vs flexible body vs full nonlinear FE (issue 6)."""

from __future__ import annotations

from pathlib import Path

import typer

from twistbeam.cli.app import console, resolve_design, user_errors, validate_app


@validate_app.command("suspension")
@user_errors
def suspension(
    design: Path | None = typer.Option(None, "--design", help="design file (.json / .toml)"),
    normalised: str | None = typer.Option(
        None, "--normalised", help="normalised L_upper,L_lower,T,R in [-1, 1]"),
    coarse: bool = typer.Option(False, "--coarse", help="coarse shell mesh (quick check)"),
    step_mm: float = typer.Option(2.0, "--step-mm", help="stroke grid [mm]"),
    n_modes: int = typer.Option(12, "--modes", help="fixed-interface modes of the flexible body"),
    out: Path = typer.Option(Path("results/validate_suspension"), "-o", "--out",
                             help="report directory"),
) -> None:
    """Run opposite/parallel stroke and lateral force with the lumped, flexible-body and full
    FE models; write the Figure 12/13 report (markdown + PNG + JSON)."""
    from twistbeam.cli.app import UserError
    from twistbeam.reference.study import run_study, write_report

    if not 0.1 <= step_mm <= 40.0:
        raise UserError(f"--step-mm = {step_mm}: rule '0.1 <= step <= 40 mm'")
    if n_modes < 0:
        raise UserError(f"--modes = {n_modes}: rule 'modes >= 0'")
    d = resolve_design(design, normalised)
    res = run_study(d, coarse=coarse, step=step_mm * 1e-3, n_modes=n_modes,
                    progress=lambda m: console.print(f"[cyan]running[/] {m}"))
    md = write_report(res, out)
    console.print(md.read_text())
    console.print(f"report: {md}")
