"""`twistbeam app`: the interactive design explorer."""

from __future__ import annotations

import os
from pathlib import Path

import typer

from twistbeam.cli.app import UserError, app, console, user_errors
from twistbeam.cli.vehicle_cmd import SURROGATE_HELP, SUSPENSION_HELP, vehicle_models


@app.command("app")
@user_errors
def app_command(
    beam_model: str = typer.Option("auto", "--beam-model",
                                   help="auto (shipped surrogate, else theory) | theory"),
    normalised: str | None = typer.Option(None, "--normalised",
                                          help="start design, normalised a,b,c,d"),
    snapshot: Path | None = typer.Option(None, "--snapshot",
                                         help="render the view to this PNG instead of a window"),
    out: Path = typer.Option(Path("results/app"), "-o", "--out",
                             help="where the Save button writes"),
    suspension: Path | None = typer.Option(None, "--suspension", help=SUSPENSION_HELP),
    surrogate: Path | None = typer.Option(None, "--surrogate", help=SURROGATE_HELP),
) -> None:
    """Explore designs interactively: sliders -> section, K&C curves, responses vs baseline."""
    from twistbeam import app as explorer_mod

    if beam_model not in ("auto", "theory"):
        raise UserError(f"--beam-model = {beam_model!r}: rule 'auto or theory'")
    vm = vehicle_models(suspension, surrogate)
    model = name = None
    if beam_model == "theory":
        model, name = vm.beam_factory("theory")(), "beam theory"
    elif suspension is not None or surrogate is not None:
        # a vehicle of its own: its surrogate, checked against its beam (refused otherwise)
        model, name = vm.surrogate().predict, f"surrogate for vehicle '{vm.vehicle.name}'"
    start = None
    if normalised is not None:
        from twistbeam.design import parse_normalised

        start = parse_normalised(normalised)
    if snapshot is None:
        if not os.environ.get("DISPLAY") and os.name != "nt":
            raise UserError("no display (DISPLAY is not set): run it on a desktop, or use "
                            "--snapshot view.png to render the explorer to a file")
        import matplotlib

        matplotlib.use("TkAgg")
        explorer_mod.run_window(model, name, out, start=start, template=vm.kc_vehicle)
        return
    ex = explorer_mod.Explorer(model, name, out, start=start, template=vm.kc_vehicle)
    console.print(f"explorer view: {ex.snapshot(snapshot)}")
