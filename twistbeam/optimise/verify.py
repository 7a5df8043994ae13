"""Verification of the picks: re-evaluate A, B, C with the lumped model identified from each
design's own nonlinear FE (`twistbeam.lumped.identify`) and report the error of the
optimisation's beam model (normally the surrogate) on f1, f2 and every response.

Error = optimisation model - FE-identified model, in the quantity's unit; the relative error
is that over the FE value. Identification costs minutes per design (FE is cached by
`run_virtual_tests`), so the main job skips it unless asked (`--verify`).
"""

from __future__ import annotations

from pathlib import Path

from twistbeam.executor import ClusterError, open_executor
from twistbeam.optimise.models import (
    BeamModelFactory,
    ResponsesFactory,
    fe_beam_model,
    kc_responses,
)
from twistbeam.optimise.problem import (
    RawEvaluation,
    _eval_chunk,
    _key,
    append_journal,
    model_tag,
    read_journal,
    score,
)
from twistbeam.optimise.run import OptimisationResult


def verify_picks(res: OptimisationResult, fe_factory: BeamModelFactory = fe_beam_model,
                 responses_factory: ResponsesFactory = kc_responses,
                 labels: tuple[str, ...] = ("A", "B", "C"), processes: int = 1,
                 cluster: str | None = None, cache_file: Path | None = None
                 ) -> list[dict[str, object]]:
    """Per pick: f1, f2 and responses from the run's model vs the FE-identified model.

    The picks are evaluated on `processes` local processes or on a Dask `cluster`, each as
    its own task. cache_file: JSONL journal of raw evaluations (the optimisation's
    evaluations.jsonl; records are tagged by model, `problem.read_journal`): a pick already
    in it is not recomputed, and each pick is appended as soon as it is known, so a run
    stopped during the verification (interrupt, lost Dask scheduler) resumes with the picks
    still missing."""
    space = res.space  # the run's free variables: a pick's layout is verified with it
    tag = model_tag(fe_factory, responses_factory, space)
    known: dict[tuple[float, ...], RawEvaluation] = (
        read_journal(cache_file, tag) if cache_file is not None else {})
    exact = {_key(res.pick(label).u): res.pick(label).u for label in labels}
    todo = [k for k in exact if k not in known]  # picks may coincide
    if todo:
        with open_executor(cluster, min(processes, len(todo)), fresh_process=False,
                           start_method="fork") as ex:
            for i, k in enumerate(todo):
                ex.submit(str(i), _eval_chunk,
                          (fe_factory, responses_factory, space, [exact[k]]))
            for o in ex.as_completed():
                if o.error is not None:
                    raise o.error
                if o.lost:
                    raise ClusterError("verification of a pick: the process running it died "
                                       "(a crash in native code or out of memory)")
                raw = o.value[0]
                known[todo[int(o.key)]] = raw
                if cache_file is not None:
                    append_journal(cache_file, tag, [raw])
    raws = [known[_key(res.pick(label).u)] for label in labels]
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
        for n in res.case.names:
            q.append({"name": n, "model": e.responses[n], "fe": fe.responses[n],
                      "error": e.responses[n] - fe.responses[n]})
        rows.append({"design": label, "u": e.u, "error": None, "quantities": q})
    return rows
