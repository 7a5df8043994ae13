"""Validation of a family surrogate: leave-one-out over its training designs and its held-out
designs, the same errors as the V's (`twistbeam.surrogate.validate`): lumped level (kx, kz,
twist moment, hinge points, mass) and system level (the K&C responses and the stress
responses of the baseline car with the predicted and the identified beam).

Writes `report.md` and `errors.json` to the output directory.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from twistbeam.errors import TwistbeamError
from twistbeam.io import atomic_write_json, atomic_write_text
from twistbeam.lumped.stress import subset
from twistbeam.surrogate.family_campaign import load_family_campaign
from twistbeam.surrogate.family_model import (
    FamilySurrogate,
    FamilySurrogateError,
    family_leave_one_out,
    settings_for,
)
from twistbeam.surrogate.model import SurrogateSettings
from twistbeam.surrogate.validate import compare_kc, lumped_errors, suspension_backend

#: rows of the report: (label, key of the case's errors)
ROWS: tuple[tuple[str, str], ...] = (
    ("kx per hinge (relative)", "kx_rel"), ("kz per hinge (relative)", "kz_rel"),
    ("twist moment M(theta) (relative)", "twist_rel"), ("mass (relative)", "mass_rel"),
    ("hinge point [mm]", "hinge_point_mm"),
    ("bump toe (response error)", "resp_bump_toe_deg"),
    ("rebound toe (response error)", "resp_rebound_toe_deg"),
    ("bump camber (response error)", "resp_bump_camber_deg"),
    ("roll stiffness", "resp_roll_stiffness_Nm_per_deg"),
    ("lateral steer compliance", "resp_lateral_steer_deg_per_kN"),
    ("lateral camber compliance", "resp_lateral_camber_deg_per_kN"),
    ("peak stress, roll", "resp_stress_roll_peak_MPa"),
    ("peak stress, lateral", "resp_stress_lateral_peak_MPa"),
    ("peak stress, cornering", "resp_stress_cornering_peak_MPa"),
    ("buckling factor (relative)", "buckling_rel"),
)
PERCENT = {k for _, k in ROWS if k != "hinge_point_mm"}


def validate_family(campaign_dir: str | Path, out_dir: str | Path,
                    settings: SurrogateSettings | None = None,
                    allow_missing: bool = False) -> dict[str, Any]:
    """LOO + held-out errors of the family surrogate of a campaign (see module);
    allow_missing: of its finished samples only (a partial campaign, said in the report)."""
    train = load_family_campaign(campaign_dir, "train", allow_missing=allow_missing)
    held = load_family_campaign(campaign_dir, "heldout", allow_missing=allow_missing)
    family = train[0][1].surrogate_name()  # a family or its variant (the hat)
    s = settings or settings_for(family)
    full = FamilySurrogate.fit(family, train, s)
    kc = suspension_backend()
    cases: list[dict[str, Any]] = []
    loo = family_leave_one_out(family, train, s)
    preds: list[tuple[str, Any, Any]] = [("loo", t, p) for t, p in zip(train, loo, strict=True)]
    for h in held:
        try:
            preds.append(("heldout", h, full.predict(h[1], extrapolate=True)))
        except FamilySurrogateError as e:
            preds.append(("heldout", h, e))
    refused = []
    for kind, (name, _, truth), pred in preds:
        if isinstance(pred, FamilySurrogateError):
            refused.append({"name": name, "kind": kind, "error": str(pred)})
            continue
        if full.stress_index is not None and truth.stress is not None:
            # the truth on the surrogate's point set: the subset's loss is the V's too
            truth = truth.model_copy(update={"stress": subset(truth.stress,
                                                              full.stress_index)})
        err: dict[str, Any] = {"name": name, "kind": kind, **lumped_errors(pred, truth)}
        try:
            k = compare_kc(kc.evaluate(pred), kc.evaluate(truth))
        except TwistbeamError as ex:  # the K&C of a poor prediction may not converge
            refused.append({"name": name, "kind": kind,
                            "error": f"K&C of the predicted beam failed: {ex}"})
            continue
        k.pop("curves")
        err.update(k)
        b = _buckling_error(pred, truth)
        if b is not None:
            err["buckling_rel"] = b
        cases.append(err)
    summary: dict[str, float | None] = {}
    for _, key in ROWS:
        for kind in ("loo", "heldout"):
            v = [c[key] for c in cases if c["kind"] == kind and key in c]
            summary[f"{key}:{kind}"] = float(np.max(v)) if v else None
    for q in ("rmse_toe_deg", "rmse_camber_deg", "rmse_spindle_x_mm"):
        summary[f"{q}:pooled"] = float(np.sqrt(np.mean([c[q] ** 2 for c in cases])))
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = {"family": family, "campaign": str(campaign_dir), "n_train": len(train),
           "train_names": [n for n, _, _ in train], "heldout_names": [n for n, _, _ in held],
           "n_heldout": len(held), "settings": s.model_dump(), "surrogate_id": full.id,
           "summary": summary, "cases": cases, "refused": refused}
    atomic_write_json(out / "errors.json", res)
    atomic_write_text(out / "report.md", _markdown(res))
    return res


def _buckling_error(pred: Any, truth: Any) -> float | None:
    """|predicted / identified - 1| of the beam's buckling factor on the baseline car
    (`twistbeam.suspension.buckling_family`; the strength cases' states of each beam); None
    if either evaluation fails or a beam has no stress model."""
    from twistbeam.suspension.evaluation import evaluate_responses  # lazy: the suspension
    from twistbeam.suspension.kc import KCSettings

    try:
        f = [evaluate_responses(b, settings=KCSettings(buckling=True)).buckling_factor
             for b in (pred, truth)]
    except TwistbeamError:
        return None
    if f[0] is None or f[1] is None or not f[1]:
        return None
    return abs(f[0] / f[1] - 1.0)


def _fmt(key: str, v: float | None) -> str:
    if v is None:
        return "-"
    return f"{100 * v:.3g} %" if key in PERCENT else f"{v:.3g}"


def _markdown(r: dict[str, Any]) -> str:
    s = r["summary"]
    lines = [f"# Family surrogate validation: {r['family']}", "",
             f"Campaign `{r['campaign']}`: {r['n_train']} training (leave-one-out) + "
             f"{r['n_heldout']} held-out designs ({', '.join(r['train_names'])}; held out: "
             f"{', '.join(r['heldout_names']) or 'none'}); surrogate `{r['surrogate_id']}`. "
             "Response "
             "errors relative to max(|response|, floor) (docs/conventions.md section 6), on "
             "the baseline car; stress relative to the identified beam cut to the "
             "surrogate's points.", "", "| quantity | LOO max | held-out max |", "|---|---|---|"]
    for label, key in ROWS:
        lines.append(f"| {label} | {_fmt(key, s.get(f'{key}:loo'))} | "
                     f"{_fmt(key, s.get(f'{key}:heldout'))} |")
    lines += ["", "Pooled opposite-stroke RMSE (LOO + held-out): "
              f"toe {s['rmse_toe_deg:pooled']:.2e} deg, camber "
              f"{s['rmse_camber_deg:pooled']:.2e} deg, spindle x "
              f"{s['rmse_spindle_x_mm:pooled']:.2e} mm.", ""]
    if r["refused"]:
        lines += ["Predictions the surrogate refused (counted apart, not in the maxima):", ""]
        lines += [f"- {c['kind']} {c['name']}: {c['error']}" for c in r["refused"]] + [""]
    return "\n".join(lines)
