"""`twistbeam optimise`, `twistbeam evaluate` (batch mode) and `twistbeam run` (the main job)."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from twistbeam.cli.app import (
    SOLVER_HELP,
    UserError,
    app,
    check_solver,
    check_solver_vehicle,
    console,
    err_console,
)
from twistbeam.cli.cluster_opt import checked, cluster_option
from twistbeam.cli.vehicle_cmd import SURROGATE_HELP, SUSPENSION_HELP, vehicle_models
from twistbeam.interrupt import InterruptedRunError
from twistbeam.io import check_output_path
from twistbeam.limits import check_limit

BEAM_MODEL_HELP = ("beam model design -> LumpedBeam: 'surrogate' (shipped RBF surrogate, "
                   "default), 'surrogate-theory' (the surrogate trained on beam theory, not "
                   "FE), 'theory' (thin-walled beam theory, no FE; slow), 'fe' (identified "
                   "from nonlinear FE; minutes per design)")


REPAIR_HELP = ("with --verify: replace a pick that fails a constraint by its own FE by the "
               "next candidate of the final population that the surrogate predicts feasible "
               "after correcting by the error observed at the failed pick, verified by its "
               "own FE (docs/stability.md)")
REPAIR_TRIES_HELP = "candidates verified per failed pick with --repair (minutes each)"


def picks_table(res) -> Table:
    """Rich table of baseline, A, B, C as the paper's Table 3 (normalised variables)."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.optimise.report import pick_table

    t = Table(title=f"case '{res.case.name}', beam model '{res.beam_model}'",
              header_style="bold")
    for col in ("", "mass [kg]", "d mass", "f2", "d f2", "T", "L_upper", "L_lower", "R"):
        t.add_column(escape(col), justify="right", no_wrap=True)  # '[kg]' is not markup
    for r in pick_table(res):
        t.add_row(r["design"], f"{r['f1_mass_kg']:.3f}", f"{r['mass_change_pct']:+.1f}%",
                  f"{r['f2_deviation']:.3f}", f"{r['f2_change']:+.3f}",
                  *(f"{r[n + '_norm']:+.3f}" for n in ("T", "L_upper", "L_lower", "R")))
    return t


def picks_mm_table(res) -> Table:
    """The same designs in mm."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.optimise.report import pick_table

    t = Table(title=escape("the same designs [mm]"), header_style="bold")
    for col in ("", "T", "L_upper", "L_lower", "R"):
        t.add_column(col, justify="right", no_wrap=True)
    for r in pick_table(res):
        t.add_row(r["design"], f"{r['T_mm']:.2f}", f"{r['L_upper_mm']:.1f}",
                  f"{r['L_lower_mm']:.1f}", f"{r['R_mm']:.1f}")
    return t


def picks_layout_table(res) -> Table | None:
    """The free layout variables of the picks (None if only the section is free)."""
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.optimise.report import pick_table

    space = res.space
    if space is None or not space.has_layout:
        return None
    t = Table(title="layout of the same designs", header_style="bold")
    t.add_column("", justify="right")
    for n in space.layout_names:
        t.add_column(n, justify="right")
    for r in pick_table(res):
        t.add_row(r["design"], *(f"{r['layout'][n]:.4g}" for n in space.layout_names))
    return t


def _optimise(case: str, beam_model: str, out: Path, pop_size: int, n_gen: int, seed: int,
              processes: int, verify: bool, resume: bool, fallback_theory: bool,
              suspension: Path | None = None, surrogate: Path | None = None,
              cluster: str | None = None, solver: str = "chain", repair: bool = False,
              repair_tries: int = 3) -> None:
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.margins import errors_for
    from twistbeam.optimise.models import (
        ModelUnavailableError,
        kc_stroke_curves,
        responses_factory_for,
    )
    from twistbeam.optimise.report import write_results
    from twistbeam.optimise.run import OptimiseSettings, run_optimisation
    from twistbeam.optimise.verify import repair_picks, verify_picks
    from twistbeam.surrogate.hot_spot import WeldToeHotSpots
    from twistbeam.suspension.layout import layout_of

    check_limit("pop_size", pop_size, "--pop-size")
    check_limit("n_gen", n_gen, "--generations")
    check_limit("evaluations", pop_size * n_gen, "--pop-size x --generations")
    check_limit("processes", processes, "--processes")
    check_solver(solver)
    if repair and not verify:
        raise UserError("--repair = on without --verify: rule 'repair replaces picks that "
                        "fail their own-FE verification: give --verify too'")
    if repair_tries < 1:
        raise UserError(f"--repair-tries = {repair_tries}: rule '>= 1'")
    check_output_path(out, kind="dir",
                      inputs=[case] if case.endswith((".json", ".toml")) else [])
    study = load_case(case)  # validated before any computation
    if solver != study.kc.solver:
        study = study.model_copy(update={"kc": study.kc.model_copy(update={"solver": solver})})
    checked(cluster)
    settings = OptimiseSettings(pop_size=pop_size, n_gen=n_gen, seed=seed, processes=processes)
    vm = vehicle_models(suspension, surrogate)  # vehicle checked before any work
    check_solver_vehicle(study.kc.solver, vm.vehicle)
    factory = vm.beam_factory(beam_model)
    try:
        beam_fn = factory()
    except ModelUnavailableError as e:
        if not fallback_theory:
            raise UserError(str(e)) from None
        err_console.print(f"[bold yellow]warning:[/] {e}\n  -> falling back to "
                          "--beam-model surrogate-theory (the surrogate trained on beam theory "
                          "instead of FE); every output names the model used.")
        beam_model = "surrogate-theory"
        factory = vm.beam_factory(beam_model)
        beam_fn = factory()
    # the surrogate's recorded held-out errors, for the case's constraint margins (only the
    # surrogate they were measured on has them; otherwise the run says they are not applied)
    errors = errors_for(vm.surrogate().id) if beam_model == "surrogate" else None
    cache = out / "evaluations.jsonl"
    if not resume:
        cache.unlink(missing_ok=True)
    console.print(f"vehicle '{vm.vehicle.name}' (beam {vm.beam.length * 1e3:g} mm, track "
                  f"{vm.vehicle.track * 1e3:g} mm); case '{study.name}', beam model "
                  f"'{beam_model}', population "
                  f"{settings.pop_size} x {settings.n_gen} generations, seed {settings.seed}, "
                  + (f"on {cluster}" if cluster else f"{settings.processes} processes"),
                  markup=False)
    responses = responses_factory_for(study.kc, vm.kc_vehicle)
    try:
        res = run_optimisation(study, factory, responses, settings, beam_model=beam_model,
                               responses_model=f"kc ({study.kc.solver} solver K&C, "
                               "evaluate_responses"
                               + (f", settings {study.kc_overrides})"
                                  if study.kc_overrides else ")"),
                               cache_file=cache, progress=True, cluster=cluster,
                               sensitivity=True,
                               # free variables not listed keep this vehicle's layout
                               space=study.space(layout_of(vm.vehicle)), errors=errors)
    except KeyboardInterrupt:
        raise InterruptedRunError(
            f"the evaluations computed so far are kept in {cache}; rerun the same command "
            "(--resume is the default) to replay them and carry on") from None
    if res.journal_discarded:
        err_console.print(f"[bold yellow]warning:[/] {escape(res.journal_discarded)}")
    for why in res.case.dropped:
        err_console.print(f"[bold yellow]warning:[/] {why}", markup=True)
    verification = repairs = None
    if verify:
        console.print("verifying A, B, C with the lumped model identified from their own "
                      "FE (minutes per design) ...")
        try:
            # hot spots from each pick's own junction FE, not the weld-toe surrogate
            fe_responses = responses_factory_for(study.kc, vm.kc_vehicle,
                                                 WeldToeHotSpots("fe"))
            verification = verify_picks(res, fe_factory=vm.beam_factory("fe"),
                                        responses_factory=fe_responses, processes=processes,
                                        cluster=cluster, cache_file=cache)
            _print_checks(verification)
            if repair:  # [] when no pick failed: the report says nothing needed repair
                repairs = []
            if repair and any(r["status"] == "failed" for r in verification):
                console.print(f"repairing the failed picks (up to {repair_tries} candidates "
                              "each, each verified by its own FE) ...")
                repairs = repair_picks(res, verification, repair_tries,
                                       fe_factory=vm.beam_factory("fe"),
                                       responses_factory=fe_responses, processes=processes,
                                       cluster=cluster, cache_file=cache)
                _print_repairs(res, repairs)
        except KeyboardInterrupt:
            raise InterruptedRunError(
                f"the evaluations and verified picks so far are kept in {cache}; rerun the "
                "same command (--resume is the default) to carry on") from None
    report = write_results(res, out, curves_fn=kc_stroke_curves(vm.kc_vehicle), beam_fn=beam_fn,
                           verification=verification, repairs=repairs)
    # the table is ~90 columns wide: never truncate it to a narrow (or non-terminal) console

    wide = Console(width=max(console.width, 100), file=console.file)
    wide.print(picks_table(res))
    wide.print(picks_mm_table(res))
    lay = picks_layout_table(res)
    if lay is not None:
        wide.print(lay)
    console.print(f"NSGA-II {res.ga_time_s:.1f} s ({res.n_evaluations} evaluations computed, "
                  f"{res.n_failed} failed); report: {report}")


def _print_checks(rows: list[dict]) -> None:
    """One line per pick: its constraints by its own FE, a failure never shown as met."""
    for r in rows:
        if r["status"] == "error":
            err_console.print(f"pick {r['design']}: own-FE evaluation failed: {r['error']}",
                              markup=False)
            continue
        bad = [c for c in r["constraints"] if c["ok"] is False]
        if not bad:
            console.print(f"pick {r['design']}: meets every constraint by its own FE",
                          markup=False)
        for c in bad:
            err_console.print(f"pick {r['design']}: FAILED by its own FE: {c['bound']}: FE "
                              f"{c['fe']:.6g}, surrogate {c['model']:.6g}", markup=False)


def _print_repairs(res, repairs: list[dict]) -> None:
    for rep in repairs:
        i = rep["replaced_by"]
        if i is None:
            err_console.print(f"pick {rep['design']}: not repaired: "
                              + ("no further candidate the surrogate predicts feasible with "
                                 "the observed error" if rep["exhausted"] else
                                 f"{len(rep['tries'])} candidate(s) failed by their own FE"),
                              markup=False)
        else:
            e = res.population[i]
            console.print(f"pick {rep['design']}: replaced by population #{i} ({e.f1:.3f} kg, "
                          f"f2 {e.f2:.4f}), which meets every constraint by its own FE "
                          f"(try {len(rep['tries'])})", markup=False)


@app.command()
def optimise(
    case: str = typer.Option("lightweight", "--case",
                             help="shipped case: 'lightweight' (default), 'paper', 'paper-end', "
                             "'axle' (section + layout free), 'paper-layout'; or a case file "
                             ".json/.toml"),
    beam_model: str = typer.Option("surrogate", "--beam-model", help=BEAM_MODEL_HELP),
    out: Path | None = typer.Option(None, "-o", "--out",
                                    help="output folder (default results/<case>)"),
    pop_size: int = typer.Option(50, "--pop-size", min=2, help="NSGA-II population"),
    n_gen: int = typer.Option(50, "--generations", min=1, help="NSGA-II generations"),
    seed: int = typer.Option(1, "--seed", help="random seed"),
    processes: int = typer.Option(2, "--processes", min=1, help="worker processes"),
    verify: bool = typer.Option(False, "--verify/--no-verify",
                                help="re-evaluate A, B, C with FE-identified lumped models"),
    repair: bool = typer.Option(False, "--repair/--no-repair", help=REPAIR_HELP),
    repair_tries: int = typer.Option(3, "--repair-tries", help=REPAIR_TRIES_HELP),
    resume: bool = typer.Option(True, "--resume/--fresh",
                                help="reuse evaluations cached in the output folder"),
    suspension: Path | None = typer.Option(None, "--suspension", help=SUSPENSION_HELP),
    surrogate: Path | None = typer.Option(None, "--surrogate", help=SURROGATE_HELP),
    cluster: str | None = cluster_option(),
    solver: str = typer.Option("chain", "--solver", help=SOLVER_HELP),
) -> None:
    """NSGA-II on a case study: Pareto set, population, picks A/B/C, plots, markdown report."""
    name = Path(case).stem if case.endswith((".json", ".toml")) else case
    _optimise(case, beam_model, out or Path("results") / name, pop_size, n_gen, seed,
              processes, verify, resume, fallback_theory=False, suspension=suspension,
              surrogate=surrogate, cluster=cluster, solver=solver, repair=repair,
              repair_tries=repair_tries)


@app.command()
def run(
    out: Path = typer.Option(Path("results/lightweight"), "-o", "--out", help="output folder"),
    processes: int = typer.Option(2, "--processes", min=1, help="worker processes"),
    verify: bool = typer.Option(False, "--verify/--no-verify",
                                help="also verify A, B, C against their own FE (minutes)"),
    repair: bool = typer.Option(False, "--repair/--no-repair", help=REPAIR_HELP),
    repair_tries: int = typer.Option(3, "--repair-tries", help=REPAIR_TRIES_HELP),
) -> None:
    """The main job (`make run`): the 'lightweight' case on the shipped surrogate.

    If no surrogate is shipped, it says so and uses 'surrogate-theory' (the surrogate trained
    on beam theory instead of FE) instead.
    """
    _optimise("lightweight", "surrogate", out, 50, 50, 1, processes, verify, resume=True,
              fallback_theory=True, repair=repair, repair_tries=repair_tries)


@app.command()
def evaluate(
    input: Path = typer.Argument(..., help="designs: .json (DesignFile objects) or .csv"),
    output: Path = typer.Option(..., "-o", "--output", help="results: .json or .csv"),
    case: str | None = typer.Option(None, "--case",
                                    help="also compute f1/f2 for this case study"),
    beam_model: str = typer.Option("surrogate", "--beam-model", help=BEAM_MODEL_HELP),
    processes: int = typer.Option(1, "--processes", min=1, help="worker processes"),
    suspension: Path | None = typer.Option(None, "--suspension", help=SUSPENSION_HELP),
    surrogate: Path | None = typer.Option(None, "--surrogate", help=SURROGATE_HELP),
    cluster: str | None = cluster_option(),
    solver: str = typer.Option("chain", "--solver", help=SOLVER_HELP),
) -> None:
    """Batch mode: evaluate the designs of INPUT (mass, K&C responses, f2) into OUTPUT.

    Exit status 0 if every design was evaluated, 1 if any failed (the error column says
    why), 130 if interrupted (the designs evaluated so far are written, marked partial; the
    same command resumes from them).
    """
    # lazy: CLI start-up (`twistbeam --help` loads no pipeline module)
    from twistbeam.batch import (
        BatchDesign,
        batch_records,
        batch_space,
        batch_vectors,
        check_families_on,
        check_in_box,
        check_output_path,
        evaluate_batch,
        load_batch_all,
        merge_records,
        write_batch,
    )
    from twistbeam.batch_families import FamilyDesign, evaluate_family_design
    from twistbeam.optimise.cases import load_case
    from twistbeam.optimise.margins import errors_for
    from twistbeam.optimise.models import responses_factory_for
    from twistbeam.optimise.problem import EvaluationPool
    from twistbeam.surrogate.family_model import load_shipped_family
    from twistbeam.suspension.kc import KCSettings
    from twistbeam.suspension.layout import layout_of

    check_solver(solver)
    inputs = [p for p in (input, Path(case) if case else None, suspension, surrogate) if p]
    check_output_path(output, inputs=tuple(inputs))
    rows = load_batch_all(input)
    designs = [d for d in rows if isinstance(d, BatchDesign)]
    others = [d for d in rows if isinstance(d, FamilyDesign)]
    check_in_box(designs)
    checked(cluster)
    study = load_case(case) if case else None
    vm = vehicle_models(suspension, surrogate)
    check_families_on(others, vm.beam)
    if others:  # said before any work: these rows get their mass, not the V's beam model
        err_console.print(f"note: {len(others)} design(s) of another family or material "
                          f"(e.g. {others[0].name}: {others[0].family}, {others[0].material}) "
                          "go through their family's beam model (the V's, or their family's "
                          "shipped surrogate: plain U, hat, downward V) scaled to their "
                          "material; the others are not evaluated and their records give "
                          "mass and section only (docs/families.md, docs/materials.md)",
                          markup=False)
    factory = vm.beam_factory(beam_model)
    if beam_model == "surrogate":
        factory()  # a surrogate that does not fit the vehicle is refused here, before work
    kc = study.kc if study else None
    if solver != "chain":  # the reference solver (KCSettings.solver; default 'chain')
        kc = (kc or KCSettings()).model_copy(update={"solver": solver})
    check_solver_vehicle(kc.solver if kc else solver, vm.vehicle)
    responses = responses_factory_for(kc, vm.kc_vehicle)
    # evaluations are also appended to a hidden file beside the output: an interrupted run
    # resumes from it; it is removed once the output is complete
    journal = output.with_name(f".{output.name}.evaluations.jsonl")
    meta = {"input": str(input), "beam_model": beam_model, "responses_model": "kc",
            "vehicle": vm.vehicle.name, "vehicle_file": str(suspension) if suspension else None,
            "beam": vm.beam.key(), "case": None, "n_designs": len(rows)}
    # the section, plus the layout variables the batch sets (others: the vehicle's)
    space = batch_space(designs, layout_of(vm.vehicle))
    with EvaluationPool(factory, responses, processes, cache_file=journal,
                        cluster=cluster, space=space) as pool:
        resolved = None
        if study is not None:
            base = pool.map([space.baseline_u()])[0] if study.needs_baseline else None
            if base is not None and not base.ok:
                raise UserError(f"baseline cannot be evaluated: {base.error}")
            resolved = study.resolve(base.responses if base else None,
                                     errors_for(vm.surrogate().id)
                                     if beam_model == "surrogate" else None)
            meta["case"] = resolved.model_dump(mode="json")
        try:
            records = evaluate_batch(designs, pool, resolved, progress=True)
        except KeyboardInterrupt:
            raws = [pool.lookup(u) for u in batch_vectors(designs, space)]
            records = merge_records(rows, batch_records(designs, raws, resolved, space),
                                    vm.beam)
            n = sum(r is not None for r in raws)
            write_batch(output, records, {**meta, "partial": True, "n_evaluated": n})
            raise InterruptedRunError(
                f"{n} of {len(designs)} designs evaluated, written to {output} marked partial "
                "(meta.partial; the others have error 'not evaluated'); rerun the same command "
                f"to evaluate the rest (kept in {journal})") from None
    records = merge_records(rows, records, vm.beam)
    if others:  # the family rows through their own surrogates (the V rows are unchanged)
        by_name = {d.name: d for d in others}
        surs = {f: load_shipped_family(f) for f in {d.section.surrogate_name() for d in others}}
        resp_model = responses()
        v_model = factory() if any(d.family == "open_v" for d in others) else None
        records = [evaluate_family_design(by_name[r["name"]], vm.beam, resp_model, surs,
                                          resolved, v_model) if r["name"] in by_name else r
                   for r in records]
    write_batch(output, records, {**meta, "partial": False})
    journal.unlink(missing_ok=True)
    failed = [r for r in records if r["error"]]
    console.print(f"{len(records)} designs evaluated ({len(failed)} failed) with beam model "
                  f"'{beam_model}': {output}", markup=False)
    if failed:
        err_console.print(f"error: {len(failed)} of {len(records)} designs failed, e.g. "
                          f"{failed[0]['name']}: {failed[0]['error']}", markup=False)
        raise typer.Exit(1)
