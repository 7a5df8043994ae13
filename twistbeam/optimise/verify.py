"""Verification of the picks: re-evaluate A, B, C with the lumped model identified from each
design's own nonlinear FE (`twistbeam.lumped.identify`) and report the error of the
optimisation's beam model (normally the surrogate) on f1, f2 and every response.

Error = optimisation model - FE-identified model, in the quantity's unit; the relative error
is that over the FE value. Identification costs minutes per design (FE is cached by
`run_virtual_tests`), so the main job skips it unless asked (`--verify`).
"""

from __future__ import annotations

from twistbeam.executor import open_executor
from twistbeam.optimise.models import (
    BeamModelFactory,
    ResponsesFactory,
    fe_beam_model,
    kc_responses,
)
from twistbeam.optimise.problem import _eval_chunk, score
from twistbeam.optimise.run import OptimisationResult


def verify_picks(res: OptimisationResult, fe_factory: BeamModelFactory = fe_beam_model,
                 responses_factory: ResponsesFactory = kc_responses,
                 labels: tuple[str, ...] = ("A", "B", "C"), processes: int = 1,
                 cluster: str | None = None) -> list[dict[str, object]]:
    """Per pick: f1, f2, the objective's and the constrained responses from the run's model
    vs the FE-identified model.

    The picks are evaluated on `processes` local processes or on a Dask `cluster`."""
    space = res.space  # the run's free variables: a pick's layout is verified with it
    tasks = [(fe_factory, responses_factory, space, [res.pick(label).u]) for label in labels]
    with open_executor(cluster, min(processes, len(tasks)), fresh_process=False,
                       start_method="fork") as ex:
        raws = [chunk[0] for chunk in ex.map(_eval_chunk, tasks)]
    rows: list[dict[str, object]] = []
    for label, raw in zip(labels, raws, strict=True):
        e = res.pick(label)
        if not raw.ok:
            rows.append({"design": label, "u": e.u, "error": raw.error, "quantities": []})
            continue
        fe = score(raw, res.case, space)
        q: list[dict[str, object]] = [
            {"name": "f1_mass_kg", "model": e.f1, "fe": fe.f1, "error": e.f1 - fe.f1},
            {"name": "f2_deviation", "model": e.f2, "fe": fe.f2, "error": e.f2 - fe.f2}]
        # the objective's responses, then the constrained ones (e.g. the beam stress)
        names = list(res.case.names)
        names += [c.response for c in res.case.constraints if c.response not in names]
        for n in names:
            if n not in e.responses or n not in fe.responses:
                continue  # e.g. a stress constraint the FE-identified beam cannot evaluate
            q.append({"name": n, "model": e.responses[n], "fe": fe.responses[n],
                      "error": e.responses[n] - fe.responses[n]})
        rows.append({"design": label, "u": e.u, "error": None, "quantities": q})
    return rows
