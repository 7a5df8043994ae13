"""Interactive design explorer (the paper's Flexsus GUI, Figure 16), on matplotlib widgets.

Four sliders set the normalised design variables; every change rebuilds the lumped beam from
the beam model (the shipped surrogate, or beam theory), runs the opposite-stroke and lateral
K&C tests in a reused multibody model and redraws: the section, toe / camber / spindle x vs
stroke against the baseline, and a table of mass and responses with their change from the
baseline. Buttons save the design file, the LumpedBeam JSON and the ADAMS .adm.

The window runs on any interactive matplotlib backend (TkAgg by default). Without a display,
`twistbeam app --snapshot out.png` renders the same view to a PNG (used for the docs).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from twistbeam.design import DESIGN_SPACE, VARIABLES, Design, save_design
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.section import Section
from twistbeam.suspension.model import SuspensionModel

BeamModel = Callable[[Design], LumpedBeam]


def default_beam_model() -> tuple[BeamModel, str]:
    """The shipped surrogate when one is installed, else beam theory; with its name."""
    try:
        from twistbeam.surrogate import load_shipped

        sur = load_shipped()
        return sur.predict, "surrogate (FE-trained RBF)"
    except Exception:  # no shipped surrogate in this install: say so in the window title
        from twistbeam.lumped.theory import theory_lumped_beam

        return theory_lumped_beam, "beam theory (no shipped surrogate found)"


@dataclass
class Evaluation:
    """One design's results shown in the window (SI inside; deg and mm on screen)."""

    design: Design
    beam: LumpedBeam
    stroke: np.ndarray          # left-wheel stroke [m]
    toe: np.ndarray             # left wheel [rad]
    camber: np.ndarray          # left wheel [rad]
    spindle_x: np.ndarray       # left wheel [m]
    responses: dict[str, float]


class Explorer:
    """The explorer's state and figure; usable headless (tests, snapshots) and in a window."""

    RESPONSE_ROWS = (
        ("beam_mass_kg", "beam mass", "kg"),
        ("bump_toe_deg", "bump toe", "deg"),
        ("bump_camber_deg", "bump camber", "deg"),
        ("rebound_toe_deg", "rebound toe", "deg"),
        ("rebound_camber_deg", "rebound camber", "deg"),
        ("roll_stiffness_Nm_per_deg", "roll stiffness", "N m/deg"),
        ("lateral_steer_deg_per_kN", "lat. compliance steer", "deg/kN"),
        ("lateral_camber_deg_per_kN", "lat. compliance camber", "deg/kN"),
    )

    def __init__(self, beam_model: BeamModel | None = None, model_name: str | None = None,
                 out_dir: Path = Path("results/app"), figure=None,
                 start: Design | None = None, template=None) -> None:
        """template: the vehicle (SuspensionTemplate; None: the shipped baseline car); the
        beam model must give beams of its beam length."""
        from twistbeam.suspension.kc import KCSettings
        from twistbeam.suspension.template import baseline_template

        if beam_model is None:
            beam_model, model_name = default_beam_model()
        self.beam_model = beam_model
        self.model_name = model_name or getattr(beam_model, "__name__", "custom")
        self.out_dir = Path(out_dir)
        self.template = template if template is not None else baseline_template()
        self.settings = KCSettings()
        self._model: SuspensionModel | None = None
        self.baseline = self.evaluate(DESIGN_SPACE.baseline())
        self.current = self.baseline if start is None else self.evaluate(start)
        self.message = ""
        self.fig = figure
        self._build_figure()
        self.redraw()

    # -- computation -------------------------------------------------------------------------
    def evaluate(self, design: Design) -> Evaluation:
        """Beam model -> LumpedBeam -> opposite stroke + lateral test -> responses."""
        from twistbeam.suspension.kc import lateral_force, opposite_stroke, responses_from
        from twistbeam.suspension.model import SuspensionModel

        beam = self.beam_model(design)
        if self._model is None:
            self._model = SuspensionModel(self.template, beam,
                                          contact_drop=self.settings.contact_drop)
        else:
            self._model.update(beam)
        stroke = opposite_stroke(self._model, self.settings)
        lateral = lateral_force(self._model, self.settings)
        r = responses_from(beam, stroke, lateral, self.settings).model_dump()
        left = stroke.wheels["left"]
        return Evaluation(design, beam, stroke.stroke, left.toe, left.camber, left.spindle_x,
                          {k: v for k, v in r.items() if isinstance(v, float)})

    def set_normalised(self, u: list[float] | np.ndarray) -> Evaluation:
        """Move to a normalised design and redraw; returns its evaluation."""
        self.current = self.evaluate(DESIGN_SPACE.from_normalised(u))
        self.message = ""
        self.redraw()
        return self.current

    # -- actions -----------------------------------------------------------------------------
    def save(self) -> list[Path]:
        """Write the current design file, LumpedBeam JSON and ADAMS .adm to out_dir."""
        from twistbeam.export.adams import write_adm

        self.out_dir.mkdir(parents=True, exist_ok=True)
        d = self.out_dir / "design.toml"
        save_design(self.current.design, d, units="mm", name="explorer")
        b = self.out_dir / "beam.json"
        self.current.beam.save(b)
        a = write_adm(self.current.beam, self.out_dir / "beam.adm",
                      origin=tuple(self.template.beam_origin))
        self.message = f"saved {d.name}, {b.name}, {a.name} in {self.out_dir}"
        self.redraw()
        return [d, b, a]

    # -- drawing -----------------------------------------------------------------------------
    def _build_figure(self) -> None:
        from matplotlib.figure import Figure
        from matplotlib.widgets import Button, Slider

        if self.fig is None:
            self.fig = Figure(figsize=(14, 8))
        fig = self.fig
        gs = fig.add_gridspec(3, 3, left=0.05, right=0.98, top=0.92, bottom=0.36,
                              wspace=0.35, hspace=0.55, width_ratios=[1.1, 1, 1])
        self.ax_section = fig.add_subplot(gs[:, 0])
        self.ax_toe = fig.add_subplot(gs[0, 1])
        self.ax_camber = fig.add_subplot(gs[1, 1])
        self.ax_x = fig.add_subplot(gs[2, 1])
        self.ax_table = fig.add_subplot(gs[:, 2])
        self.sliders: dict[str, Slider] = {}
        u0 = DESIGN_SPACE.to_normalised(self.current.design)
        for i, name in enumerate(VARIABLES):
            ax = fig.add_axes((0.10, 0.20 - 0.045 * i, 0.40, 0.03))
            s = Slider(ax, name, -1.0, 1.0, valinit=float(u0[i]), valstep=0.01)
            s.on_changed(self._on_slider)
            self.sliders[name] = s
        self.button_save = Button(fig.add_axes((0.68, 0.13, 0.16, 0.05)),
                                  "Save design + beam + .adm")
        self.button_save.on_clicked(lambda _e: self.save())
        self.button_reset = Button(fig.add_axes((0.86, 0.13, 0.1, 0.05)), "Baseline")
        self.button_reset.on_clicked(lambda _e: self._reset())

    def _on_slider(self, _value: float) -> None:
        u = [self.sliders[n].val for n in VARIABLES]
        try:
            self.set_normalised(u)
        except ValueError as e:  # a rule of the design space; show it, keep the last design
            self.message = f"not evaluated: {e}"
            self.redraw()

    def _reset(self) -> None:
        for s in self.sliders.values():
            s.eventson = False
            s.set_val(0.0)
            s.eventson = True
        self.set_normalised([0.0] * 4)

    def redraw(self) -> None:
        from twistbeam.report.section_plot import plot_section

        cur, base = self.current, self.baseline
        mm = cur.design.as_mm()
        for name, s in self.sliders.items():
            s.valtext.set_text(f"{s.val:+.2f}  ({mm[name]:.1f} mm)")
        ax = self.ax_section
        ax.clear()
        plot_section(ax, Section(cur.design), title="section", legend=False)
        for ax, y, yb, label, scale in (
            (self.ax_toe, cur.toe, base.toe, "toe [deg]", 180 / math.pi),
            (self.ax_camber, cur.camber, base.camber, "camber [deg]", 180 / math.pi),
            (self.ax_x, cur.spindle_x, base.spindle_x, "spindle x [mm]", 1e3),
        ):
            ax.clear()
            ax.plot(base.stroke * 1e3, yb * scale, color="0.6", lw=1.5, label="baseline")
            ax.plot(cur.stroke * 1e3, y * scale, color="tab:blue", lw=1.8, label="design")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        self.ax_toe.set_title("opposite stroke, left wheel")
        self.ax_toe.legend(fontsize=7)
        self.ax_x.set_xlabel("left wheel stroke [mm]")
        ax = self.ax_table
        ax.clear()
        ax.axis("off")
        rows = [["", "design", "baseline", "change"]]
        for key, label, unit in self.RESPONSE_ROWS:
            v, vb = cur.responses.get(key), base.responses.get(key)
            if v is None or vb is None:
                continue
            ch = f"{100 * (v - vb) / abs(vb):+.1f} %" if abs(vb) > 1e-12 else "-"
            rows.append([f"{label} [{unit}]", f"{v:.4g}", f"{vb:.4g}", ch])
        table = ax.table(cellText=rows, cellLoc="right", bbox=(0.0, 0.35, 1.0, 0.65),
                         colWidths=[0.46, 0.18, 0.18, 0.18])
        table.auto_set_font_size(False)
        table.set_fontsize(8)
        self.fig.suptitle(f"twistbeam explorer  -  beam model: {self.model_name}", fontsize=11)
        ax.text(0.0, 0.05, self.message, transform=ax.transAxes, fontsize=8, wrap=True,
                color="darkred" if self.message.startswith("not") else "darkgreen")
        if self.fig.canvas is not None:
            self.fig.canvas.draw_idle()

    def snapshot(self, path: str | Path) -> Path:
        """Render the current view to a PNG."""
        from twistbeam.report.figures import save_figure

        return save_figure(self.fig, path)


def run_window(beam_model: BeamModel | None = None, model_name: str | None = None,
               out_dir: Path = Path("results/app"), start: Design | None = None,
               template=None) -> None:
    """Open the explorer in an interactive window (blocks until it is closed)."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(14, 8))
    explorer = Explorer(beam_model, model_name, out_dir, figure=fig, start=start,
                        template=template)
    fig._twistbeam_explorer = explorer  # type: ignore[attr-defined]  # keep widgets alive while the window is open
    plt.show()
