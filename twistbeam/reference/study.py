"""The validation study (paper section 3.3, Figures 12-13): lumped vs flexible vs full FE.

`run_study(design, ...)` runs the opposite stroke, the parallel stroke and the lateral force
tests (same and opposite direction) with the three models in one process, measures each model's
wall time for the same sweep, and computes per response the RMSE and maximum error of the lumped
and of the flexible model against the full nonlinear FE. `write_report` writes markdown, PNG and
JSON. Times: the model's build in the solver plus the K&C sweep; the offline steps (FE virtual
tests and identification for the lumped beam, the shell matrices and Craig-Bampton reduction for
the flexible body) are reported separately.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from twistbeam.design import Design
from twistbeam.mesh import BeamMesh, MeshSettings
from twistbeam.reference.curves import LateralCurves, StrokeCurves
from twistbeam.reference.geometry import SuspensionGeometry, baseline_geometry

COARSE_MESH = MeshSettings(n_links=12, along_per_half_link=1, across_lower=3, across_arc=2,
                           across_upper=3)
RESPONSES = ("toe", "camber", "spindle_x", "roll_moment")
UNITS = {"toe": ("deg", np.degrees), "camber": ("deg", np.degrees),
         "spindle_x": ("mm", lambda v: 1e3 * v), "roll_moment": ("N m", lambda v: v)}


def lumped_beam_for(design: Design, n: int = 24, hinge_placement: str = "shear_centre"):
    """The lumped beam: FE-identified (`twistbeam.lumped.identify`) when that stage exists,
    else beam theory; twist springs in Eq. 1 form. Returns (beam, source)."""
    from twistbeam.reference.springs import with_eq1_springs

    try:
        from twistbeam.lumped import identify as _id  # noqa: F401
        from twistbeam.lumped.identify import IdentifySettings, identify
        beam = identify(design, IdentifySettings(n=n, hinge_placement=hinge_placement))
        source = "FE-identified (twistbeam.lumped.identify)"
    except ImportError:
        from twistbeam.lumped.theory import theory_lumped_beam

        beam = theory_lumped_beam(design, n=n, hinge_placement=hinge_placement)
        source = "beam theory (twistbeam.lumped.theory; identification not available)"
    return with_eq1_springs(beam), source


def response(c: StrokeCurves, name: str) -> np.ndarray:
    """Left-wheel response (roll moment: axle) of a stroke test, SI."""
    if name == "roll_moment":
        return c.roll_moment
    return getattr(c, name)[:, 0]


@dataclass
class StudyResult:
    design_mm: dict
    curves: dict[str, dict[str, StrokeCurves]]      # model -> test -> curves
    lateral: dict[str, dict[str, LateralCurves]]    # model -> case -> curves
    times: dict[str, float]                         # model -> K&C wall time [s]
    offline: dict[str, float]                       # preprocessing wall times [s]
    info: dict = field(default_factory=dict)

    def errors(self, model: str, test: str = "opposite") -> dict[str, dict[str, float]]:
        """RMSE and max error vs the full FE per response, SI and % of the FE peak-to-peak."""
        ref = self.curves["full_fe"][test]
        c = self.curves[model][test]
        out = {}
        for r in RESPONSES:
            a, b = response(c, r), response(ref, r)
            e = a - b
            ptp = float(np.ptp(b))
            rmse = float(np.sqrt(np.mean(e**2)))
            out[r] = {"rmse": rmse, "max": float(np.max(np.abs(e))), "ptp": ptp,
                      "rmse_pct": 100 * rmse / ptp if ptp > 0 else float("nan"),
                      "max_pct": 100 * float(np.max(np.abs(e))) / ptp if ptp > 0 else
                      float("nan")}
        k, kr = c.roll_stiffness(), ref.roll_stiffness()
        out["roll_stiffness"] = {"value": k, "ref": kr, "err_pct": 100 * (k - kr) / kr}
        for q in ("toe", "camber"):
            v = getattr(self.lateral[model]["same"], f"{q}_per_N")[0]
            vr = getattr(self.lateral["full_fe"]["same"], f"{q}_per_N")[0]
            out[f"lateral_{q}"] = {"value": v, "ref": vr, "err_pct": 100 * (v - vr) / vr}
        return out


def run_study(design: Design, geometry: SuspensionGeometry | None = None, *,
              coarse: bool = False, step: float = 0.002, s_max: float = 0.040,
              n_modes: int = 12, n: int = 24, hinge_placement: str = "shear_centre",
              progress=None) -> StudyResult:
    """Run the three models on the same K&C tests (see module docstring)."""
    from twistbeam.reference.craig_bampton import reduce_beam
    from twistbeam.reference.flexbody import ExudynAxle
    from twistbeam.reference.fullfe import FullFESettings, FullSuspensionFE
    from twistbeam.section import STEEL, Section

    geometry = geometry or baseline_geometry()
    mesh_settings = COARSE_MESH if coarse else MeshSettings()
    say = progress or (lambda msg: None)
    curves: dict = {}
    lateral: dict = {}
    times: dict = {}
    offline: dict = {}

    def sweep(name, model):
        t0 = time.perf_counter()
        curves[name] = {t: model.stroke(t, s_max, step) for t in ("opposite", "parallel")}
        lateral[name] = {c: model.lateral(c) for c in ("same", "opposite")}
        times[name] = time.perf_counter() - t0

    say("lumped model")
    t0 = time.perf_counter()
    beam, source = lumped_beam_for(design, n, hinge_placement)
    offline["lumped_beam"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    lm = ExudynAxle(geometry, lumped=beam)
    build_l = time.perf_counter() - t0
    sweep("lumped", lm)
    times["lumped"] += build_l

    say("flexible body (Craig-Bampton)")
    t0 = time.perf_counter()
    cb = reduce_beam(BeamMesh(Section(design), mesh_settings), STEEL, n_modes)
    offline["craig_bampton"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    fm = ExudynAxle(geometry, flexible=cb)
    build_f = time.perf_counter() - t0
    sweep("flexible", fm)
    times["flexible"] += build_f

    say("full nonlinear FE")
    sweep("full_fe", FullSuspensionFE(design, geometry, FullFESettings(beam="shell",
                                                                       mesh=mesh_settings)))
    say("beam-element FE")
    sweep("beam_fe", FullSuspensionFE(design, geometry, FullFESettings(beam="beam_elements",
                                                                       n_elements=2 * n)))
    return StudyResult(design_mm=design.as_mm(), curves=curves, lateral=lateral, times=times,
                       offline=offline,
                       info={"lumped_source": source, "mesh": mesh_settings.__dict__,
                             "n_modes": n_modes, "n": n, "hinge_placement": hinge_placement,
                             "step_mm": step * 1e3, "s_max_mm": s_max * 1e3,
                             "cb_frequencies_Hz": cb.frequencies.tolist()})


MODEL_STYLE = {"full_fe": ("k-", "full FE (shell)"), "beam_fe": ("k:", "beam-element FE"),
               "flexible": ("C0--", "flexible body (CB)"), "lumped": ("C3-", "lumped")}


def plot(res: StudyResult, path: Path, test: str = "opposite") -> Path:
    """Figure 12 layout (toe, camber, spindle x vs stroke) plus roll moment vs roll angle."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from twistbeam.report.figures import save_figure

    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    for model, (style, label) in MODEL_STYLE.items():
        c = res.curves[model][test]
        s = c.s * 1e3
        for ax, r in zip(axs.flat[:3], ("toe", "camber", "spindle_x"), strict=True):
            unit, f = UNITS[r]
            ax.plot(s, f(response(c, r)), style, label=label)
            ax.set_xlabel("left wheel stroke [mm]")
            ax.set_ylabel(f"left {r.replace('_', ' ')} [{unit}]")
        axs[1, 1].plot(np.degrees(c.roll_angle), c.roll_moment, style, label=label)
    axs[1, 1].set_xlabel("roll angle [deg]")
    axs[1, 1].set_ylabel("roll moment [N m]")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
    axs[0, 0].legend(fontsize=8)
    dm = ", ".join(f"{k} {v:.4g}" for k, v in res.design_mm.items())
    fig.suptitle(f"{test} stroke, design (mm): {dm}")
    return save_figure(fig, path)


def report_markdown(res: StudyResult, png: str) -> str:
    lines = ["# Suspension validation: lumped vs flexible body vs full nonlinear FE\n",
             f"Design (mm): {res.design_mm}. Lumped beam: {res.info['lumped_source']}, "
             f"n = {res.info['n']}, hinges at {res.info['hinge_placement']}, Eq. 1 springs. "
             f"Flexible: Craig-Bampton, 6 static + {res.info['n_modes']} fixed-interface modes. "
             f"Shell mesh {res.info['mesh']}. Grid {res.info['step_mm']:g} mm over "
             f"+-{res.info['s_max_mm']:g} mm.\n", f"![responses]({png})\n",
             "## Errors against the full FE (opposite stroke, left wheel; roll moment of the axle)"
             "\n", "| response | unit | FE peak-to-peak | model | RMSE | RMSE % p-p | max error |"
             " max % p-p |", "|---|---|---|---|---|---|---|---|"]
    for model in ("lumped", "flexible", "beam_fe"):
        e = res.errors(model)
        for r in RESPONSES:
            unit, f = UNITS[r]
            d = e[r]
            lines.append(f"| {r} | {unit} | {f(d['ptp']):.4g} | {model} | {f(d['rmse']):.3g} | "
                         f"{d['rmse_pct']:.2f} | {f(d['max']):.3g} | {d['max_pct']:.2f} |")
    lines += ["", "| quantity | full FE | lumped | err % | flexible | err % | beam FE | err % |",
              "|---|---|---|---|---|---|---|---|"]
    el, ef, eb = res.errors("lumped"), res.errors("flexible"), res.errors("beam_fe")
    conv = {"roll_stiffness": ("N m/deg", np.pi / 180),
            "lateral_toe": ("deg/kN", 180 / np.pi * 1e3),
            "lateral_camber": ("deg/kN", 180 / np.pi * 1e3)}
    for q, (unit, f) in conv.items():
        lines.append(f"| {q} [{unit}] | {el[q]['ref'] * f:.4g} | {el[q]['value'] * f:.4g} | "
                     f"{el[q]['err_pct']:.2f} | {ef[q]['value'] * f:.4g} | {ef[q]['err_pct']:.2f}"
                     f" | {eb[q]['value'] * f:.4g} | {eb[q]['err_pct']:.2f} |")
    t = res.times
    lines += ["", "## Wall time for the same K&C sweep (opposite + parallel stroke, lateral same + "
              "opposite), measured in this run\n", "| model | time [s] | / lumped |",
              "|---|---|---|"]
    for m in ("lumped", "flexible", "full_fe", "beam_fe"):
        lines.append(f"| {m} | {t[m]:.3g} | {t[m] / t['lumped']:.1f} |")
    lines.append("\nOffline (not in the times above): " + ", ".join(
        f"{k} {v:.3g} s" for k, v in res.offline.items()))
    return "\n".join(lines) + "\n"


def write_report(res: StudyResult, out_dir: Path) -> Path:
    """Markdown + PNG + JSON into out_dir; returns the markdown path."""
    from twistbeam.io import atomic_write_json, atomic_write_text

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    plot(res, out_dir / "suspension_opposite.png", "opposite")
    plot(res, out_dir / "suspension_parallel.png", "parallel")
    md = out_dir / "validation_suspension.md"
    atomic_write_text(md, report_markdown(res, "suspension_opposite.png"))
    atomic_write_json(out_dir / "validation_suspension.json", {
        "design_mm": res.design_mm, "times_s": res.times, "offline_s": res.offline,
        "info": res.info, "errors": {m: res.errors(m) for m in ("lumped", "flexible",
                                                                  "beam_fe")},
        "curves": {m: {t: c.to_dict() for t, c in v.items()} for m, v in res.curves.items()},
        "lateral": {m: {t: c.to_dict() for t, c in v.items()} for m, v in res.lateral.items()}})
    return md
