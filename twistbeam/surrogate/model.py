"""RBF surrogate: four normalised design variables -> the FE-identified `LumpedBeam`.

The paper (section 3.4) trains radial-basis-function networks on 25 Box-Behnken samples to
predict every lumped quantity. Here one `scipy.interpolate.RBFInterpolator` (kernel, polynomial
degree and smoothing are `SurrogateSettings`) maps u in [-1, 1]^4 to the vector of all
FE-dependent quantities of all hinges at once:

- per hinge: kx, kz (bending springs) and the twist spring, either as its secant stiffness
  M(theta)/theta on a fixed angle grid (`twist='grid'`, returned as a 'table' spring) or as the
  five Eq. 1 parameters k, log a, b, c1, c2 (`twist='eq1'`, only if the training springs are
  Eq. 1);
- per hinge: the hinge point (x, y, z);
- the link mass properties, either exactly from the section (`links='section'`: polygon
  integrals, `twistbeam.surrogate.closed_form.exact_links`; checked against the training beams at
  fit time) or interpolated like the rest (`links='rbf'`).

Normalisation (`normalise`): 'ratio' interpolates each stiffness divided by its fast
beam-theory reference value (E Ix / l, E Iz / l, thin-walled Wagner twist; see `reference`),
'log' its logarithm, 'none' the raw value. The section dimensions enter stiffness as powers
(Ix ~ T L^3, J ~ T^3 L), so the raw values vary by factors of 5-10 over the box; the ratio
varies by a few per cent and is far easier to interpolate.

`predict` runs no FE, reads no cache: it evaluates the interpolant and the closed-form section
integrals (a few ms). The training data (the sample beams themselves), the settings, the schema
version and the code version are stored in one JSON file; loading refits the interpolant
(milliseconds for 25 samples). All SI units.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from scipy.interpolate import RBFInterpolator

from twistbeam import __version__
from twistbeam.design import DESIGN_SPACE, BeamTemplate, Design, DesignError, DesignSpace
from twistbeam.errors import InputError
from twistbeam.executor import pinned_blas
from twistbeam.io import atomic_write_text, content_hash, load_structured
from twistbeam.lumped.beam import (
    SCHEMA_VERSION,
    SI_UNITS,
    Hinge,
    Link,
    LumpedBeam,
    TwistSpring,
)
from twistbeam.lumped.provenance import SURROGATE, Provenance, SurrogatePrediction
from twistbeam.lumped.stress import BeamStress, common_points, subset
from twistbeam.section import STEEL
from twistbeam.surrogate.closed_form import exact_links, reference_stiffness, stress_reference

SURROGATE_SCHEMA = 1
FILE_KIND = "twistbeam-surrogate"
SHIPPED_NAME = "surrogate.json"

Kernel = Literal["thin_plate_spline", "cubic", "quintic", "linear", "multiquadric",
                 "inverse_multiquadric", "inverse_quadratic", "gaussian"]
_NEEDS_EPSILON = {"multiquadric", "inverse_multiquadric", "inverse_quadratic", "gaussian"}
_MIN_DEGREE = {"thin_plate_spline": 1, "cubic": 1, "quintic": 2, "linear": 0,
               "multiquadric": 0}


class SurrogateError(InputError):
    """A surrogate cannot be built, loaded or evaluated as asked; the message says why."""


class SurrogateSettings(BaseModel):
    """How the surrogate interpolates (stored in the file; a mismatch on load is an error)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    kernel: Kernel = Field("cubic", description="RBFInterpolator kernel")
    degree: int = Field(1, ge=-1, le=3, description="degree of the added polynomial")
    smoothing: float = Field(0.0, ge=0.0, description="RBF smoothing (0 = interpolate)")
    epsilon: float | None = Field(None, gt=0.0, description="shape parameter (some kernels)")
    twist: Literal["grid", "eq1"] = Field(
        "grid", description="twist spring as the secant stiffness on an angle grid, or Eq. 1 "
        "parameters")
    twist_grid_max_deg: float | None = Field(
        None, gt=0.0, le=20.0, description="last hinge angle of the twist grid [deg]; None: "
        "a grid over each hinge's own identified angle range, the range itself interpolated "
        "too (beyond it the table continues with its end slope, as identified tables do)")
    twist_grid_points: int = Field(17, ge=3, le=200,
                                   description="grid points including theta = 0")
    normalise: Literal["ratio", "log", "none"] = Field(
        "ratio", description="interpolate stiffness / beam-theory reference, log, or raw")
    links: Literal["section", "rbf"] = Field(
        "section", description="link mass properties exactly from the section, or interpolated")
    stress_points: int = Field(
        12, ge=1, le=10_000, description="surface points per hinge the stress model keeps: "
        "a design-independent set chosen from training beams that carry every point "
        "(`twistbeam.lumped.stress.common_points`, docs/surrogate.md)")
    stress_normalise: Literal["ratio", "none"] = Field(
        "ratio", description="interpolate the stress model's stresses divided by their "
        "beam-theory scales (`reference.stress_reference`: T, c/I, 1/A), or raw")

    @model_validator(mode="after")
    def _check(self) -> SurrogateSettings:
        if self.kernel in _NEEDS_EPSILON and self.epsilon is None:
            raise SurrogateError(f"kernel = {self.kernel!r}: rule 'this kernel needs epsilon'")
        lo = _MIN_DEGREE.get(self.kernel, -1)
        if self.degree < lo:
            raise SurrogateError(f"degree = {self.degree} with kernel {self.kernel!r}: rule "
                                 f"'degree >= {lo}' (else the interpolant is not well posed)")
        return self



#: links='section' accepts identified links within this relative difference of the exact
#: section links (lumped.mass agrees to 1e-7; lumped.theory's 48-chord polygon to 5e-5)
LINKS_SECTION_TOL = 2e-4

#: identified angle range assumed for an Eq. 1 training spring (its table range is unknown) [deg]
EQ1_RANGE_DEG = 1.0


def _identified_range(hg: Hinge) -> float:
    """Largest hinge angle [rad] at which the twist spring was identified."""
    t = hg.twist
    return float(t.table[0][-1]) if t.kind == "table" else math.radians(EQ1_RANGE_DEG)


def _fractions(s: SurrogateSettings) -> np.ndarray:
    return np.linspace(0.0, 1.0, s.twist_grid_points)


@dataclass(frozen=True)
class TrainingSample:
    """One campaign result: its name, design and identified LumpedBeam."""

    name: str
    design: Design
    beam: LumpedBeam


# ---------------------------------------------------------------------------------------------
# features: beam -> vector (and back)
# ---------------------------------------------------------------------------------------------


def _fwd(y: np.ndarray, ref: np.ndarray | float, mode: str) -> np.ndarray:
    if mode == "ratio":
        return y / ref
    if mode == "log":
        return np.log(y)
    return y


def _inv(v: np.ndarray, ref: np.ndarray | float, mode: str) -> np.ndarray:
    if mode == "ratio":
        return v * ref
    if mode == "log":
        return np.exp(v)
    return v


def _ref_point(ref, placement: str, s: SurrogateSettings) -> np.ndarray:
    """Reference hinge point (x, 0, z) [m]: the interpolant learns the offset from it."""
    if s.normalise == "none":
        return np.zeros(3)
    x, z = ref.centroid if placement == "centroid" else ref.shear_centre
    return np.array([x, 0.0, z])


@dataclass(frozen=True)
class _Layout:
    n: int
    length: float
    hinge_placement: Literal["centroid", "shear_centre"]
    translational: bool = False  # hinges carry shear/axial springs (interpolated as logs)
    # beam geometry (length == `length`)
    template: BeamTemplate = field(default_factory=BeamTemplate)
    twist_bending: bool = False  # hinges carry the bending-twist coupling (interpolated)

    @property
    def h(self) -> int:
        return self.n - 1


def _beam_template(beam: LumpedBeam, template: BeamTemplate | None) -> BeamTemplate:
    """The beam geometry of a training beam: `template`, else the default section template
    with the beam's length."""
    return template if template is not None else BeamTemplate(length=beam.length)


def _features(design: Design, beam: LumpedBeam, s: SurrogateSettings,
              template: BeamTemplate | None = None) -> np.ndarray:
    """The vector the RBF interpolates for one beam (see module docstring); `template`: the
    beam geometry (default: the section template with the beam's length)."""
    ref = reference_stiffness(design, beam.n, _beam_template(beam, template))
    kx = np.array([hg.kx for hg in beam.hinges])
    kz = np.array([hg.kz for hg in beam.hinges])
    parts = [_fwd(kx, ref.kx, s.normalise), _fwd(kz, ref.kz, s.normalise)]
    if s.twist == "grid":
        if s.twist_grid_max_deg is None:  # grid relative to each hinge's identified range
            top = np.array([_identified_range(hg) for hg in beam.hinges])
            parts.append(top)
        else:
            top = np.full(len(beam.hinges), math.radians(s.twist_grid_max_deg))
        th = top[:, None] * _fractions(s)[None, 1:]
        sec = np.array([hg.twist.moment(th[i]) / th[i] for i, hg in enumerate(beam.hinges)])
        parts.append(_fwd(sec, ref.twist_secant(th), s.normalise).ravel())
    else:
        rows = []
        for i, hg in enumerate(beam.hinges):
            t = _eq1_spring(hg)
            if t is None:
                raise SurrogateError(f"hinge {i}: twist spring kind {hg.twist.kind!r} and no Eq. 1 "
                                     "alternative: rule \"twist='eq1' needs Eq. 1 training "
                                     "springs (use twist='grid')\"")
            k, a, b, c1, c2 = t.eq1_parameters
            rows.append([float(_fwd(np.array(k), ref.kt, s.normalise)), math.log(a), b, c1, c2])
        parts.append(np.array(rows).ravel())
    parts.append((np.array([hg.point for hg in beam.hinges])
                  - _ref_point(ref, beam.hinge_placement, s)).ravel())
    if beam.hinges[0].translational is not None:
        # shear and axial hinge springs [N/m] span decades over the box: interpolate logs
        parts.append(np.log(np.array([hg.translational for hg in beam.hinges])).ravel())
    if _has_twist_bending(beam):
        # bending-twist coupling (c_x, c_z) [N m/rad^2] (`twistbeam.lumped.wagner`); c_x is ~0
        # for symmetric sections, so raw values, not ratios
        parts.append(np.array([hg.twist_bending for hg in beam.hinges]).ravel())
    if s.links == "rbf":
        parts.append(np.array([[lk.mass, *lk.com, *lk.inertia] for lk in beam.links]).ravel())
    return np.concatenate(parts)


def _has_twist_bending(beam: LumpedBeam) -> bool:
    return any(v != 0.0 for hg in beam.hinges for v in hg.twist_bending)


def _eq1_spring(hg: Hinge) -> TwistSpring | None:
    """The hinge's Eq. 1 spring: its twist spring, or the identified alternative form."""
    if hg.twist.kind == "eq1":
        return hg.twist
    alt = getattr(hg, "twist_alternative", None)
    return alt if alt is not None and alt.kind == "eq1" else None


def _beam_from_features(design: Design, v: np.ndarray, lay: _Layout, s: SurrogateSettings,
                        provenance: Provenance) -> LumpedBeam:
    """The LumpedBeam of a predicted feature vector `v`. The predicted values are checked
    here, once over the arrays, against the rules the models' validators enforce (finite,
    stiffness > 0, twist moment increasing, translational springs > 0); the ~70 objects of
    the beam are then built without pydantic's per-object validation (`model_construct`:
    the same fields and values, ~3 ms per design less)."""
    h, n = lay.h, lay.n
    if not np.all(np.isfinite(v)):
        bad = int(np.flatnonzero(~np.isfinite(v))[0])
        raise SurrogateError(f"predicted feature {bad} = {v[bad]}: rule 'finite' (too far "
                             "from the training samples)")
    ref = reference_stiffness(design, n, lay.template)
    o = 0
    kx = _inv(v[o:o + h], ref.kx, s.normalise)
    o += h
    kz = _inv(v[o:o + h], ref.kz, s.normalise)
    o += h
    springs: list[TwistSpring] = []
    if s.twist == "grid":
        if s.twist_grid_max_deg is None:
            top = v[o:o + h]
            o += h
            if np.any(top <= 0):
                raise SurrogateError(f"predicted twist angle ranges {top.tolist()} rad: rule "
                                     "'> 0' (too far from the training samples)")
        else:
            top = np.full(h, math.radians(s.twist_grid_max_deg))
        grids = top[:, None] * _fractions(s)[None, :]
        th = grids[:, 1:]
        g = th.shape[1]
        sec = _inv(v[o:o + h * g].reshape(h, g), ref.twist_secant(th), s.normalise)
        o += h * g
        moments = np.concatenate([np.zeros((h, 1)), sec * th], axis=1)
        # TwistSpring's rules: angles increase from 0 (top > 0, increasing fractions), the
        # moment increases from 0 (and is finite: the sum of finite features, checked here)
        falling = np.any(np.diff(moments, axis=1) <= 0, axis=1) | ~np.all(
            np.isfinite(moments), axis=1)
        if np.any(falling):
            i = int(np.flatnonzero(falling)[0])
            raise SurrogateError(
                f"hinge {i}: the predicted twist moment curve is not increasing "
                f"({np.round(moments[i], 3).tolist()} N m on "
                f"{np.round(np.degrees(grids[i]), 3).tolist()} deg) -- the design is too far "
                "from the training samples")
        springs = [TwistSpring.model_construct(kind="table", k=None, a=None, b=None, c1=None,
                                               c2=None, angles=a, moments=m)
                   for a, m in zip(grids.tolist(), moments.tolist(), strict=True)]
    else:
        p = v[o:o + 5 * h].reshape(h, 5)
        o += 5 * h
        for i in range(h):
            k = float(_inv(np.array(p[i, 0]), ref.kt, s.normalise))
            try:
                springs.append(TwistSpring(kind="eq1", k=k, a=math.exp(p[i, 1]), b=p[i, 2],
                                           c1=p[i, 3], c2=p[i, 4]))
            except ValidationError as e:
                raise SurrogateError(f"hinge {i}: predicted Eq. 1 parameters are invalid: "
                                     f"{e.errors()[0]['msg']}") from None
    pts = v[o:o + 3 * h].reshape(h, 3) + _ref_point(ref, lay.hinge_placement, s)
    o += 3 * h
    trans = None
    if lay.translational:
        trans = np.exp(v[o:o + 3 * h].reshape(h, 3))
        o += 3 * h
    tb = np.zeros((h, 2))
    if lay.twist_bending:
        tb = v[o:o + 2 * h].reshape(h, 2)
        o += 2 * h
    if s.links == "rbf":
        lv = v[o:o + 10 * n].reshape(n, 10)
        o += 10 * n
        ell = lay.length / n

        links = [Link(mass=lv[i, 0], com=lv[i, 1:4].tolist(), inertia=lv[i, 4:10].tolist(),
                      y_start=-0.5 * lay.length + i * ell,
                      y_end=-0.5 * lay.length + (i + 1) * ell) for i in range(n)]
    else:
        links = exact_links(design, n, lay.template)
    if o != len(v):
        raise SurrogateError(f"internal: feature vector length {len(v)} != layout {o}")
    # Hinge's rules: 0 < kx, kz <= 1e12 N m/rad, finite values, translational springs > 0
    soft = ~((kx > 0) & (kz > 0) & (kx <= 1e12) & (kz <= 1e12)
             & np.isfinite(kx) & np.isfinite(kz))
    if np.any(soft):
        i = int(np.flatnonzero(soft)[0])
        raise SurrogateError(f"hinge {i}: predicted kx = {kx[i]:.4g}, kz = {kz[i]:.4g} "
                             "N m/rad: rule '0 < bending stiffness <= 1e12' (too far from the "
                             "training samples)")
    if not np.all(np.isfinite(pts)):
        raise SurrogateError("predicted hinge points: rule 'finite' (too far from the "
                             "training samples)")
    if trans is not None and not np.all((trans > 0) & np.isfinite(trans)):
        i = int(np.flatnonzero(~np.all((trans > 0) & np.isfinite(trans), axis=1))[0])
        raise SurrogateError(f"hinge {i}: predicted translational springs "
                             f"{trans[i].tolist()} N/m: rule 'all > 0 and finite' (too far "
                             "from the training samples)")
    trans_rows: list = [None] * h if trans is None else trans.tolist()
    hinges = [Hinge.model_construct(point=p, kx=a, kz=b, twist=t, twist_alternative=None,
                                    translational=tr, twist_bending=c)
              for p, a, b, t, tr, c in zip(pts.tolist(), kx.tolist(), kz.tolist(), springs,
                                           trans_rows, tb.tolist(), strict=True)]
    # LumpedBeam's rules hold by construction: n links and n - 1 hinges of the training
    # layout (n and length validated with the training beams), no stress model yet
    return LumpedBeam.model_construct(schema_version=SCHEMA_VERSION, units=SI_UNITS, n=n,
                                      length=lay.length, hinge_placement=lay.hinge_placement,
                                      links=links, hinges=hinges, provenance=provenance,
                                      stress=None)


def _common_stress_points(samples: list[TrainingSample], n_points: int
                          ) -> tuple[list[TrainingSample], list[list[int]] | None]:
    """The samples with their stress models cut to one design-independent point set of
    `n_points` per hinge (`twistbeam.lumped.stress.common_points`, stresses rounded to 6
    significant digits), and that set; unchanged (and None) unless every sample carries a
    stress model with the same, more than `n_points`, points in mesh order."""
    st = [s.beam.stress for s in samples if s.beam.stress is not None]
    if len(st) < len(samples):
        return samples, None
    a0 = st[0].arrays()
    if a0["points"].shape[1] <= n_points:
        return samples, None
    for x in st[1:]:
        a = x.arrays()
        if a["points"].shape != a0["points"].shape or not np.array_equal(a["surfaces"],
                                                                         a0["surfaces"]):
            return samples, None  # points chosen per design: not interpolable

    index = common_points(st, n_points)
    out = [TrainingSample(s.name, s.design, s.beam.model_copy(
        update={"stress": subset(x, index)}))
        for s, x in zip(samples, st, strict=True)]
    return out, index


class _StressInterpolant:
    """The lumped stress model (`LumpedBeam.stress`) interpolated like the other quantities.

    Fitted only when every training beam has a stress model with the same shapes and the same
    points in mesh order (identified with `IdentifySettings.stress_points = None`: every
    surface point of each hinge's span, so point k is the same shell and surface in every
    design); otherwise None (predictions then have `stress = None`). One RBF (the surrogate's
    kernel and degree) over the flattened twist angles [rad], twist stresses and unit stresses
    [MPa, MPa/kN(m)] and point positions [m]; with `stress_normalise='ratio'` the stresses are
    divided by their beam-theory scales first (T, c/I, 1/A: the RBF learns a slowly varying
    ratio, as for the springs) and multiplied back at the predicted design.
    """

    def __init__(self, rbf: Any, Y: np.ndarray, shapes: dict[str, tuple[int, ...]],
                 surfaces: list[list[int]], end_distance: float, normalise: bool,
                 template: BeamTemplate | None) -> None:
        self.rbf, self.Y, self.shapes = rbf, Y, shapes
        self.surfaces, self.end_distance = surfaces, end_distance
        self.normalise, self.template = normalise, template

    @staticmethod
    def scales(design: Design, template: BeamTemplate | None, normalise: bool
               ) -> dict[str, np.ndarray | float]:
        """Per block the factor its values are divided by before interpolation: the
        beam-theory scales of `reference.stress_reference` (twist: T; unit stresses per Mx,
        Mz: c/I; per Vx, Vz: 1/A), or 1."""
        if not normalise:
            return {"twist": 1.0, "unit": 1.0}

        r = stress_reference(design, template)
        return {"twist": r.twist,
                "unit": np.array([r.Mx, r.Mz, r.V, r.V])[None, :, None, None]}

    @classmethod
    def _row(cls, a: dict[str, np.ndarray], sc: dict[str, np.ndarray | float]) -> np.ndarray:
        return np.concatenate([(a[k] / sc.get(k, 1.0)).ravel() * cls.SCALE[k]
                               for k in cls.ORDER])

    ORDER: tuple[str, ...] = ("angles", "twist", "unit", "points")
    SCALE: ClassVar[dict[str, float]] = {"angles": 1.0, "twist": 1e-6, "unit": 1e-3,
                                         "points": 1.0}

    @classmethod
    def fit(cls, samples: list[TrainingSample], u: np.ndarray, settings: SurrogateSettings,
            template: BeamTemplate | None = None) -> _StressInterpolant | None:
        st = [smp.beam.stress for smp in samples if smp.beam.stress is not None]
        if len(st) < len(samples):
            return None
        a0 = st[0].arrays()
        shapes = {k: tuple(a0[k].shape) for k in cls.ORDER}
        rows = []
        norm = settings.stress_normalise == "ratio"
        for smp, x in zip(samples, st, strict=True):
            a = x.arrays()
            if ({k: tuple(a[k].shape) for k in cls.ORDER} != shapes
                    or not np.array_equal(a["surfaces"], a0["surfaces"])):
                return None  # points chosen per design: not interpolable
            rows.append(cls._row(a, cls.scales(smp.design, template, norm)))
        Y = np.array(rows)

        rbf = RBFInterpolator(u, Y, kernel=settings.kernel, degree=settings.degree,
                              smoothing=settings.smoothing, epsilon=settings.epsilon)
        return cls(rbf, Y, shapes, a0["surfaces"].tolist(),
                   float(st[0].end_distance), norm, template)

    def predict(self, u: np.ndarray, design: Design):
        v = self.rbf(u[None, :])[0]
        sc = self.scales(design, self.template, self.normalise)
        out: dict[str, np.ndarray] = {}
        o = 0
        for k in self.ORDER:
            size = int(np.prod(self.shapes[k]))
            out[k] = v[o:o + size].reshape(self.shapes[k]) / self.SCALE[k] * sc.get(k, 1.0)
            o += size
        if np.any(np.diff(out["angles"], axis=1) <= 0):
            raise SurrogateError("predicted stress-table twist angles are not increasing: the "
                                 "design is too far from the training samples")
        return BeamStress.from_arrays(out["angles"], out["twist"], out["unit"], out["points"],
                                      self.surfaces, self.end_distance,
                                      {"source": "surrogate (interpolated stress model)"})


# ---------------------------------------------------------------------------------------------
# the surrogate
# ---------------------------------------------------------------------------------------------


def feature_matrix(samples: list[TrainingSample], settings: SurrogateSettings,
                   template: BeamTemplate | None = None) -> np.ndarray:
    """The interpolated vectors of the samples, (N, m); template: their beam geometry."""
    return np.array([_features(s.design, s.beam, settings, template) for s in samples])


class Surrogate:
    """RBF surrogate fitted to campaign samples. Build with `fit`, `load` or `load_shipped`."""

    def __init__(self, samples: list[TrainingSample], settings: SurrogateSettings,
                 meta: dict[str, Any] | None = None, space: DesignSpace = DESIGN_SPACE,
                 features: np.ndarray | None = None, template: BeamTemplate | None = None) -> None:
        self.settings = settings
        self.samples = list(samples)
        self.meta = dict(meta or {})
        self.space = space
        if not self.samples:
            raise SurrogateError("0 training samples: rule 'at least 6 samples'")
        #: the beam geometry the surrogate was trained for (length from the training beams)
        self.template = _beam_template(self.samples[0].beam, template)
        #: per hinge, the positions of the stress points kept in the training beams' full
        #: point lists (None: the samples' stress models were kept as given)
        self.stress_point_index: list[list[int]] | None = None
        self.samples, self.stress_point_index = _common_stress_points(self.samples,
                                                                      settings.stress_points)
        self._check_samples()
        b0 = self.samples[0].beam
        self.layout = _Layout(b0.n, b0.length, b0.hinge_placement,
                              b0.hinges[0].translational is not None, self.template,
                              _has_twist_bending(b0))
        self.u_train = np.array([space.to_normalised(s.design) for s in self.samples])
        Y = (feature_matrix(self.samples, settings, self.template) if features is None
             else features)

        # the fits solve with LAPACK: pinned, so that their weights are the same bits
        # whatever BLAS threads the caller runs with (a surrogate fitted at 2 threads differs
        # from one fitted at 1 in the last bits of its predictions, and a surrogate read
        # once per process (`load`) must not depend on which caller read it first)
        with pinned_blas():
            try:
                self._rbf = RBFInterpolator(self.u_train, Y, kernel=settings.kernel,
                                            degree=settings.degree,
                                            smoothing=settings.smoothing,
                                            epsilon=settings.epsilon)
            except (ValueError, np.linalg.LinAlgError) as e:
                raise SurrogateError(f"cannot fit the RBF interpolant to {len(self.samples)} "
                                     f"samples with {settings.kernel}/degree "
                                     f"{settings.degree}: {e}") from None
            self._stress = _StressInterpolant.fit(self.samples, self.u_train, settings,
                                                  self.template)
        # ids of surrogates without stress stay as they were: the stress settings do not enter
        key: dict[str, Any] = {"settings": settings.model_dump(
            exclude=None if self._stress is not None else {"stress_points",
                                                           "stress_normalise"}),
            "u": self.u_train.round(9), "y": Y.round(9)}
        if self._stress is not None:  # ids of surrogates without stress stay as they were
            Ys = self._stress.Y  # relative to each column's largest value: 6 digits of each
            key["stress"] = (Ys / np.maximum(np.abs(Ys).max(axis=0), 1e-300)).round(6)
        if self.template != BeamTemplate():  # the baseline's ids stay as they were
            key["beam"] = self.template.key()
        self.id = content_hash(key)

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def fit(cls, samples: list[TrainingSample], settings: SurrogateSettings | None = None,
            meta: dict[str, Any] | None = None, features: np.ndarray | None = None,
            template: BeamTemplate | None = None) -> Surrogate:
        """Fit to training samples (each a design with its identified LumpedBeam).
        `features`: precomputed `feature_matrix(samples, settings, template)` (LOO loops);
        template: the beam geometry of the training beams (default: the section template
        with their length)."""
        return cls(samples, settings or SurrogateSettings(), meta, features=features,
                   template=template)

    def _check_samples(self) -> None:
        s = self.samples
        need = 6  # a degree-1 polynomial in 4 variables has 5 terms; one more to interpolate
        if len(s) < need:
            raise SurrogateError(f"{len(s)} training samples: rule 'at least {need} samples'")
        b0 = s[0].beam
        names = set()
        for smp in s:
            b = smp.beam
            if smp.name in names:
                raise SurrogateError(f"sample {smp.name!r}: rule 'sample names are unique'")
            names.add(smp.name)
            if _has_twist_bending(b) != _has_twist_bending(b0):
                raise SurrogateError(f"sample {smp.name!r}: rule 'all samples have the hinges' "
                                     "bending-twist coupling, or none has' (re-identify)")
            if (b.hinges[0].translational is None) != (b0.hinges[0].translational is None):
                raise SurrogateError(f"sample {smp.name!r}: rule 'all samples have hinge "
                                     "translational springs, or none has'")
            for f in ("n", "length", "hinge_placement"):
                if getattr(b, f) != getattr(b0, f):
                    raise SurrogateError(
                        f"sample {smp.name!r}: {f} = {getattr(b, f)!r} but sample "
                        f"{s[0].name!r} has {getattr(b0, f)!r}: rule 'all samples share {f}'")
        if abs(b0.length - self.template.length) > 1e-9:
            raise SurrogateError(f"training beams have length {b0.length} m: rule 'length == "
                                 f"beam template length {self.template.length} m'")
        u = np.array([self.space.to_normalised(x.design) for x in s])
        if len(np.unique(u.round(9), axis=0)) != len(u):
            raise SurrogateError("training designs: rule 'all designs distinct' (a repeated "
                                 "design makes the interpolation matrix singular)")
        if self.settings.links == "section":
            # the exact section links must be what identification produced, else interpolate
            for smp in s:
                ex = exact_links(smp.design, b0.n, self.template)
                for i, (a, e) in enumerate(zip(smp.beam.links, ex, strict=True)):
                    va = np.array([a.mass, *a.com, *a.inertia])
                    ve = np.array([e.mass, *e.com, *e.inertia])
                    scale = np.array([e.mass, 0.05, 0.05, 0.05, *([max(e.inertia[:3])] * 6)])
                    err = float(np.max(np.abs(va - ve) / scale))
                    if err > LINKS_SECTION_TOL:
                        raise SurrogateError(
                            f"sample {smp.name!r} link {i}: identified mass properties differ "
                            f"from the exact section values by {err:.2e} (relative): rule "
                            "\"links='section' needs prismatic section links (use "
                            "links='rbf')\"")

    # -- evaluation --------------------------------------------------------------------------
    def normalised(self, design: Design) -> np.ndarray:
        return self.space.to_normalised(design)

    def predict(self, design: Design, *, extrapolate: bool = False) -> LumpedBeam:
        """The LumpedBeam of a design (no FE, no cache). A design outside the training box
        raises `DesignError` unless `extrapolate=True` (then flagged in provenance)."""
        if not isinstance(design, Design):
            raise DesignError(f"design = {design!r}: rule 'a twistbeam.design.Design'")
        u = self.normalised(design)
        lo, hi = self.u_train.min(axis=0), self.u_train.max(axis=0)
        outside = [(name, float(ui), float(a), float(b))
                   for name, ui, a, b in zip(("L_upper", "L_lower", "T", "R"), u, lo, hi,
                                             strict=True)
                   if ui < a - 1e-9 or ui > b + 1e-9]
        if outside and not extrapolate:
            name, ui, a, b = outside[0]
            raise DesignError(f"{name} = {ui:.4g} (normalised): rule '{a:g} <= {name} <= {b:g}' "
                              "(surrogate training bounds; pass extrapolate=True to "
                              "extrapolate)")
        v = self._rbf(u[None, :])[0]
        prov = Provenance(
            source=SURROGATE, design_mm=design.as_mm(),
            code_version=__version__,
            surrogate=SurrogatePrediction(
                surrogate_id=self.id, normalised=u.round(12).tolist(),
                extrapolated=bool(outside), training_source=self.meta.get("training_source"),
                settings=self.settings.model_dump()))
        beam = _beam_from_features(design, v, self.layout, self.settings, prov)
        if self._stress is not None:
            beam.stress = self._stress.predict(u, design)
        return beam

    @property
    def has_stress(self) -> bool:
        """True if the training beams carried stress models (then predictions do too)."""
        return self._stress is not None

    # -- files -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "kind": FILE_KIND, "schema_version": SURROGATE_SCHEMA, "code_version": __version__,
            "surrogate_id": self.id, "settings": self.settings.model_dump(), "meta": self.meta,
            "design_space_mm": {"lower": (self.space.lower * 1e3).tolist(),
                                "upper": (self.space.upper * 1e3).tolist()},
            "material": {"E": STEEL.E, "nu": STEEL.nu, "rho": STEEL.rho},
            "beam_geometry": self.template.key(),
            "samples": [{"name": s.name, "design_m": s.design.as_array().tolist(),
                         "beam": s.beam.model_dump(mode="json")} for s in self.samples],
        }

    def save(self, path: str | Path) -> Path:
        """Write the surrogate (training data, settings, versions) as compact JSON, atomically."""
        path = Path(path)
        atomic_write_text(path, json.dumps(self.to_dict(), separators=(",", ":")) + "\n")
        path.chmod(0o644)  # package data must be world-readable (mkstemp creates 0600)
        return path

    @classmethod
    def load(cls, path: str | Path, *, expect_settings: SurrogateSettings | None = None,
             expect_meta: dict[str, Any] | None = None) -> Surrogate:
        """Read a surrogate file. A newer/older schema, a different design space or material,
        or settings / meta entries that differ from `expect_*` raise `SurrogateError`.

        A file is read once per process (~2 s: validation of the training beams and the RBF
        fits): a later load of the same file (same resolved path and content hash) returns
        the same object, whose arrays are read-only (`_freeze`), so that no user can change
        what the next one is given."""
        path = Path(path)
        key = _load_key(path)
        sur = _LOADED.get(key) if key is not None else None
        if sur is None:
            sur = cls._read(path)
            if key is not None:
                sur._freeze()
                if len(_LOADED) >= 4:  # a few files per process at most (vehicles)
                    _LOADED.pop(next(iter(_LOADED)))
                _LOADED[key] = sur
        settings = sur.settings
        if expect_settings is not None and settings != expect_settings:
            a, b = settings.model_dump(), expect_settings.model_dump()
            diff = ", ".join(f"{k} = {a[k]!r} (expected {b[k]!r})" for k in a if a[k] != b[k])
            raise SurrogateError(f"{path}: built with other settings: {diff}; retrain with "
                                 "`twistbeam train` or use matching settings")
        for k, v in (expect_meta or {}).items():
            if sur.meta.get(k) != v:
                raise SurrogateError(f"{path}: meta {k} = {sur.meta.get(k)!r}: rule "
                                     f"'{k} == {v!r}' (surrogate built for other settings)")
        return sur

    def _freeze(self) -> None:
        """Make the arrays of this surrogate read-only (its interpolants' and the training
        samples' stress arrays): a shared, loaded surrogate raises on a write instead of
        handing a changed model to its next user."""
        objs: list[Any] = [self, self._rbf]
        if self._stress is not None:
            objs += [self._stress, self._stress.rbf]
        objs += [smp.beam.stress for smp in self.samples if smp.beam.stress is not None]
        for o in objs:
            arrays = list(vars(o).values())
            if isinstance(o, BeamStress):
                arrays = list(o.arrays().values())
            for a in arrays:
                if isinstance(a, np.ndarray):
                    a.flags.writeable = False

    @classmethod
    def _read(cls, path: Path) -> Surrogate:
        """`load` without the cache and the `expect_*` checks."""
        try:  # the one reader: bounded size and depth, a directory or non-UTF-8 named
            raw = load_structured(path, "surrogate file", suffixes=(".json",))
        except SurrogateError:
            raise
        except InputError as e:
            raise SurrogateError(str(e)) from None
        if not isinstance(raw, dict) or raw.get("kind") != FILE_KIND:
            kind = raw.get("kind") if isinstance(raw, dict) else type(raw).__name__
            raise SurrogateError(f"{path}: kind = {kind!r}: rule 'kind == {FILE_KIND!r}' "
                                 "(not a surrogate file)")
        sv = raw.get("schema_version")
        if not isinstance(sv, int) or sv != SURROGATE_SCHEMA:
            why = ("written by a newer twistbeam; upgrade" if isinstance(sv, int)
                   and sv > SURROGATE_SCHEMA else "an old format; regenerate it with "
                   "`twistbeam train`")
            raise SurrogateError(f"{path}: schema_version = {sv!r}: rule 'schema_version == "
                                 f"{SURROGATE_SCHEMA}' ({why})")
        try:
            settings = SurrogateSettings.model_validate(raw["settings"])
        except ValidationError as e:
            raise SurrogateError(f"{path}: settings: {e.errors()[0]['loc']}: "
                                 f"{e.errors()[0]['msg']}") from None
        space = DESIGN_SPACE
        want = {"lower": (space.lower * 1e3).tolist(), "upper": (space.upper * 1e3).tolist()}
        if not np.allclose(raw["design_space_mm"]["lower"], want["lower"]) or not np.allclose(
                raw["design_space_mm"]["upper"], want["upper"]):
            raise SurrogateError(f"{path}: design space {raw['design_space_mm']} mm: rule "
                                 f"'equals the current design space {want} mm'")
        mat = raw.get("material", {})
        if mat != {"E": STEEL.E, "nu": STEEL.nu, "rho": STEEL.rho}:
            raise SurrogateError(f"{path}: material {mat}: rule 'equals twistbeam.section.STEEL'")
        samples = [TrainingSample(s["name"], Design(*s["design_m"]),
                                  LumpedBeam.model_validate(s["beam"])) for s in raw["samples"]]
        geo = raw.get("beam_geometry")  # absent in files written before it was recorded
        try:
            template = BeamTemplate.from_key(geo) if isinstance(geo, dict) else None
        except (DesignError, TypeError) as e:
            raise SurrogateError(f"{path}: beam_geometry {geo}: {e}") from None
        sur = cls(samples, settings, raw.get("meta", {}), space, template=template)
        sur.path = path
        return sur

    #: the file the surrogate was loaded from (None if fitted in this process)
    path: Path | None = None

    def check_beam(self, template: BeamTemplate, vehicle: str = "the vehicle",
                   vehicle_file: str | Path | None = None) -> None:
        """Refuse a vehicle whose beam geometry (`SuspensionTemplate.beam_template()`) differs
        from the one the surrogate was trained for: `SurrogateError` naming both values and
        the commands that train a matching surrogate. Surrogates are reusable across vehicles
        with the same beam (length, included angle, material): hardpoints, bushings and
        springs do not enter the FE virtual tests."""
        mine, theirs = self.template.key(), template.key()
        diff = [f"{k} = {mine[k]:g} (surrogate) vs {theirs[k]:g} ({vehicle})"
                for k in mine if abs(mine[k] - theirs[k]) > 1e-6]
        if diff:
            src = f"surrogate {self.path}" if self.path is not None else "surrogate"
            vf = str(vehicle_file) if vehicle_file is not None else "VEHICLE.json"
            raise SurrogateError(
                f"{src} was trained for another beam: {'; '.join(diff)}: rule 'the surrogate's "
                f"beam geometry equals the vehicle's'; train a matching one with `twistbeam "
                f"campaign --suspension {vf} --out DIR` then `twistbeam train --campaign DIR "
                f"--out SURROGATE.json`")


#: surrogates read in this process, by (resolved path, content hash) (`Surrogate.load`)
_LOADED: dict[tuple[str, str], Surrogate] = {}


def _load_key(path: Path) -> tuple[str, str] | None:
    """(resolved path, SHA-256 of the bytes) of a surrogate file; None if it cannot be read
    (`Surrogate._read` then says why). Hashing the 4 MB shipped file costs ~10 ms, a read
    ~2 s: a file rewritten in place (a retrain) is read again."""
    try:
        return str(path.resolve()), hashlib.sha256(path.read_bytes()).hexdigest()
    except OSError:
        return None


def shipped_path() -> Path:
    """Path of the shipped surrogate in the package data."""
    return Path(str(resources.files("twistbeam") / "data" / SHIPPED_NAME))


def load_shipped(expect_settings: SurrogateSettings | None = None) -> Surrogate:
    """The surrogate shipped as package data (trained on the FE campaign)."""
    p = shipped_path()
    if not p.exists():
        raise SurrogateError(f"no shipped surrogate at {p}: run `twistbeam campaign --out DIR` "
                             "and `twistbeam train --campaign DIR` to create it")
    return Surrogate.load(p, expect_settings=expect_settings)


def leave_one_out(samples: list[TrainingSample], settings: SurrogateSettings | None = None,
                  meta: dict | None = None, template: BeamTemplate | None = None
                  ) -> list[LumpedBeam]:
    """For each sample, the prediction of a surrogate fitted to all the other samples.

    A left-out Box-Behnken edge point lies on the training box's face, so it is inside the
    bounds of the remaining samples except when it is the only one at a level; those
    predictions extrapolate (flagged in provenance)."""
    settings = settings or SurrogateSettings()
    Y = feature_matrix(samples, settings, template)
    out = []
    for i, smp in enumerate(samples):
        keep = [j for j in range(len(samples)) if j != i]
        sur = Surrogate.fit([samples[j] for j in keep], settings, meta, features=Y[keep],
                            template=template)
        out.append(sur.predict(smp.design, extrapolate=True))
    return out
