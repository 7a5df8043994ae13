"""`twistbeam run`: the main job on the shipped defaults (what `make run` calls)."""

from __future__ import annotations

from pathlib import Path

import typer

from twistbeam.cli.app import app, console, user_errors


@app.command()
@user_errors
def run(out: Path = typer.Option(Path("results"), "-o", "--out", help="output folder")) -> None:
    """Main job: the baseline section report (the optimisation case study replaces it)."""
    from twistbeam.cli.section_cmd import section_table
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.report.section_plot import draw_section
    from twistbeam.section import Section

    sec = Section(DESIGN_SPACE.baseline())
    console.print(section_table(sec))
    console.print(f"drawing: {draw_section(sec, out / 'baseline_section.png')}")
