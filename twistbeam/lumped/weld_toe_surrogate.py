"""Weld-toe unit hot-spot fields over the design space, and a design's `HotSpotModel`.

The junction FE (`fe.junction.build_junction`: six linear solves of the graded shell beam,
~12-35 s) gives a design's `WeldToe`: the IIW hot-spot s11 at P toe points x 2 surfaces per
unit end load. The toe points are the across-shell columns of the beam mesh, the same list for
every design of one `MeshSettings`, so the fields of different designs can be interpolated
point by point. Stored (`WeldToeSurrogate`, JSON): the training designs (normalised to
[-1, 1], `DesignSpace`) and their fields times T^2 (thin-walled open-section stresses scale
about as 1/T for bending and 1/T^2 for twist; the scaling flattens what the interpolant has to
follow). Prediction: a thin-plate-spline RBF with a linear polynomial (scipy
`RBFInterpolator`), exact at the training designs; toe points from the design's own mesh
midline. Held-out accuracy is measured by `benchmarks/weld_toe_campaign.py` and stated in
docs/junction.md. Units: Pa per N / N m, m.

`hot_spot_model(beam)` is the entry point of the fatigue evaluation: the design's
`WeldHotSpotModel` (hinge states -> IIW hot-spot stress [Pa] at both beam ends' toes) with its
weld-toe fields from the shipped surrogate (`source="surrogate"`, ~ms) or from the design's
own junction FE (`source="fe"`, the verification of a pick). It lives in `lumped` (not
`surrogate`) so that the suspension's fatigue evaluation, below the surrogate layer, can call
it.
"""

from __future__ import annotations

from functools import cache, cached_property, lru_cache
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field
from scipy.interpolate import RBFInterpolator

from twistbeam.design import DESIGN_SPACE, BeamTemplate, Design
from twistbeam.errors import InputError
from twistbeam.executor import pinned_blas
from twistbeam.fe.junction import build_junction
from twistbeam.io import atomic_write_text
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.lumped.weld_hotspot import WeldHotSpotModel, WeldToe
from twistbeam.mesh import BeamMesh, MeshSettings
from twistbeam.section import Section


class WeldToeSurrogate(BaseModel):
    """Training data of the weld-toe field interpolant (JSON) and its prediction."""

    model_config = ConfigDict(extra="forbid")

    length: float = Field(gt=0, description="beam length [m] of every training design")
    mesh: dict = Field(description="MeshSettings of the junction FE (field: value)")
    rule: str = "linear"
    u: list[list[float]] = Field(description="(N, 4) normalised training designs")
    scaled_unit: list[list[float]] = Field(description="(N, 6 P 2) unit fields x T^2")
    n_points: int = Field(gt=0, description="P toe points")
    names: list[str] = Field(default_factory=list)
    provenance: dict = Field(default_factory=dict)

    @cached_property
    def _rbf(self) -> Any:
        # pinned as the V's surrogate fit (`Surrogate.__init__`): from 12 P ~ 600 field
        # columns (48 toe points) LAPACK's sums on two threads give other last bits of the
        # weights than on one, and the interpolant, fitted at its first prediction, must not
        # depend on that caller's BLAS threads
        with pinned_blas():
            return RBFInterpolator(np.asarray(self.u, float),
                                   np.asarray(self.scaled_unit, float),
                                   kernel="thin_plate_spline", degree=1)

    def predict(self, design: Design) -> WeldToe:
        """The design's `WeldToe` from the interpolant (toe points from its mesh)."""
        u = DESIGN_SPACE.to_normalised(design)
        vals = self._rbf(u[None])[0] / design.T**2
        settings = MeshSettings(**self.mesh)
        gm = BeamMesh(Section(design, BeamTemplate(length=self.length)), settings)
        xz = gm.midline_xz
        mid = 0.5 * (xz[:-1] + xz[1:])
        pts = np.column_stack([mid[:, 0], np.full(len(mid), 0.5 * self.length), mid[:, 1]])
        return WeldToe(unit_stress=vals.reshape(6, self.n_points, 2).tolist(),
                       points=pts.tolist(), length=self.length, thickness=design.T,
                       rule=self.rule, h_toe=0.4 * design.T,
                       provenance={"surrogate": True, "training_designs": len(self.u)})

    def save(self, path: str | Path) -> Path:
        atomic_write_text(path, self.model_dump_json())
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> WeldToeSurrogate:
        return cls.model_validate_json(Path(path).read_text())


def fit(samples: list[tuple[str, Design, WeldToe]], length: float, mesh: MeshSettings,
        provenance: dict | None = None) -> WeldToeSurrogate:
    """A surrogate from (name, design, its FE `WeldToe`) training samples."""
    P = len(samples[0][2].points)
    if any(len(t.points) != P for _, _, t in samples):
        raise InputError("weld-toe samples with different toe point counts: rule 'one mesh'")
    return WeldToeSurrogate(
        length=length, mesh={k: getattr(mesh, k) for k in mesh.__dataclass_fields__},
        u=[DESIGN_SPACE.to_normalised(d).tolist() for _, d, _ in samples],
        scaled_unit=[(t.unit() * d.T**2).ravel().tolist() for _, d, t in samples],
        n_points=P, names=[n for n, _, _ in samples], provenance=provenance or {})


def shipped_path(vehicle: str = "baseline") -> Path:
    """A shipped weld-toe surrogate (`benchmarks/weld_toe_campaign.py --vehicle V --ship`):
    data/weld_toe_surrogate.json for the baseline vehicle, data/weld_toe_surrogate.<V>.json
    for another shipped vehicle V."""
    tail = "" if vehicle == "baseline" else f".{vehicle}"
    name = f"weld_toe_surrogate{tail}.json"
    return _data_folder() / name


@cache
def _data_folder() -> Path:
    # resolved once (a resolve walks the path's components: ~0.1 ms, per design twice)
    return Path(__file__).resolve().parents[1] / "data"


@lru_cache(maxsize=4)
def _load(path: Path) -> WeldToeSurrogate:
    return WeldToeSurrogate.load(path)


def shipped(length: float | None = None) -> WeldToeSurrogate:
    """The shipped surrogate for a beam length [m] (default the baseline's), loaded once per
    process; InputError naming the length when none is shipped for it."""
    files = sorted(shipped_path().parent.glob("weld_toe_surrogate*.json"))
    if length is None:
        return _load(shipped_path())
    for f in files:
        sur = _load(f)
        if abs(sur.length - length) <= 1e-6:
            return sur
    have = ", ".join(f"{_load(f).length} m" for f in files)
    raise InputError(f"beam length = {length} m: rule 'a shipped weld-toe surrogate's beam "
                     f"length ({have}); train one with benchmarks/weld_toe_campaign.py "
                     "--vehicle, or source='fe''")


def beam_design(beam: LumpedBeam) -> Design:
    """The design a lumped beam was built for (its provenance's `design_mm`)."""
    mm = beam.provenance.design_mm
    if mm is None:
        raise InputError("beam.provenance.design_mm = None: rule 'a beam that records its "
                         "design (identified, surrogate or beam theory)'")
    return Design.from_mm(mm["L_upper"], mm["L_lower"], mm["T"], mm["R"])


def hot_spot_model(beam: LumpedBeam, design: Design | None = None, *,
                   source: Literal["surrogate", "fe"] = "surrogate",
                   surrogate: WeldToeSurrogate | None = None,
                   mesh: MeshSettings | None = None) -> WeldHotSpotModel:
    """The fatigue evaluation's `HotSpotModel` of a design: IIW structural hot-spot stress
    [Pa] (type a, linear rule, s11 normal to the toe) at both beam-end weld toes from stacked
    hinge states (S, 5, H) -> (S, 4 P) (`WeldHotSpotModel`).

    beam: the design's lumped beam (any source; its end hinges' positions and twist
    springs); design: default the beam's `provenance.design_mm`; source: 'surrogate' (the
    weld-toe fields interpolated, `surrogate` or the shipped one, ~ms; refused when the beam
    length differs from the surrogate's; default: the shipped one of the beam's length) or
    'fe' (the design's own junction FE,
    `fe.junction.build_junction` at `mesh` (default MeshSettings()), 12-35 s).
    """
    d = design if design is not None else beam_design(beam)
    if source == "fe":
        j = build_junction(d, length=beam.length, mesh=mesh or MeshSettings())
        toe = WeldToe.from_junction(j, beam.length, d.T)
        toe.provenance["source"] = "design's own junction FE (fe.junction)"
        return WeldHotSpotModel(beam, toe)
    if source != "surrogate":
        raise InputError(f"source = {source!r}: rule 'surrogate or fe'")
    sur = surrogate or shipped(beam.length)
    if abs(beam.length - sur.length) > 1e-6:
        raise InputError(f"beam length = {beam.length} m: rule 'the weld-toe surrogate's beam "
                         f"length {sur.length} m (train one for this vehicle with "
                         "benchmarks/weld_toe_campaign.py, or source='fe')'")
    return WeldHotSpotModel(beam, sur.predict(d))
