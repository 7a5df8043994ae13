"""A section family's RBF surrogate: normalised family parameters -> the FE-identified
`LumpedBeam`, the V surrogate's method (`twistbeam.surrogate.model`) on the family's own
definition.

What the V's surrogate takes from its `Section`, this one takes from the `FamilySection`:
- inputs: the family's surrogate variables normalised over its box
  (`twistbeam.surrogate.family_campaign.box`);
- reference stiffnesses the interpolated springs are divided by (`normalise='ratio'`):
  E Ix c / l and E Iz c / l (c = 1 - Ixz^2 / (Ix Iz)), and the open thin-walled twist
  G P T^3 / (3 l), from the wall quadrature (`FamilySection.wall_geometry`, milliseconds, no
  sectionproperties). The V's twist reference also carries Wagner's cubic term; here the
  ratio learns it (and, for the U, the ends' large warping restraint);
- the reference hinge point: the wall's centroid (the hinge sits on the shear centre; the
  RBF learns the offset), for the downward V its thin-walled shear centre
  (`SHEAR_CENTRE_REFERENCE`);
- links: exactly the identification's (`links_from_geometry` on the wall geometry);
- the stress model's scales: T, c / I per bending axis, 1 / A.

The quantities interpolated are the V's: kx, kz, the twist secant on each hinge's own angle
grid (and that range), hinge points, shear/axial spring logs, the bending-twist coupling, the
stress model on a design-independent point subset. The material: the training beams' (S355);
another material with the same E, nu and density (every steel of the library) gives the same
beam, any other is refused. All SI.
"""

from __future__ import annotations

import json
import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import RBFInterpolator

from twistbeam import __version__
from twistbeam.errors import InputError
from twistbeam.executor import pinned_blas
from twistbeam.io import atomic_write_text, content_hash, load_structured
from twistbeam.lumped.beam import Hinge, LumpedBeam, TwistSpring
from twistbeam.lumped.provenance import SURROGATE, Provenance, SurrogatePrediction
from twistbeam.lumped.stress import BeamStress, common_points, subset
from twistbeam.lumped.theory import links_from_geometry
from twistbeam.sections import FamilySection, make_section
from twistbeam.surrogate.family_campaign import (
    box,
    normalised,
    section_family,
    surrogate_spec,
    surrogate_variables,
)
from twistbeam.surrogate.model import (
    SurrogateError,
    SurrogateSettings,
    _fractions,
    _fwd,
    _identified_range,
    _inv,
)

FILE_KIND = "twistbeam-family-surrogate"
#: the shipped family surrogates: twistbeam/data/families/<family>.surrogate.json
SCHEMA = 1


#: the families' default: the V's settings with the twist springs interpolated as logarithms
#: (the bending springs keep the ratio, `_bending_mode`). On
#: the U's campaign (10 Box-Behnken designs) the twist moment's LOO max / held-out error was
#: 139 % / 28.5 % with 'ratio' (one LOO prediction refused), 71 % / 6.0 % with 'log' (none
#: refused): the U's ends restrain its warping, so its hinge springs are far from the open
#: thin-walled G J / l the ratio divides by, and vary by decades along the beam
FAMILY_SETTINGS = SurrogateSettings(normalise="log")
#: per family where it differs: the downward V twists nearly uniformly (its legs run through
#: its shear centre, so its warping is small and its springs are near G P T^3 / (3 l)): on
#: its campaign's first 10 Box-Behnken designs the V's 'ratio' gave a LOO twist-moment /
#: roll-stiffness max of 15.7 % / 0.61 %, 'log' 55 % / 20.8 % (docs/families.md)
FAMILY_SETTINGS_OF = {"down_v": SurrogateSettings(normalise="ratio")}


def settings_for(family: str) -> SurrogateSettings:
    """The surrogate settings of a family (`FAMILY_SETTINGS` unless `FAMILY_SETTINGS_OF`)."""
    return FAMILY_SETTINGS_OF.get(family, FAMILY_SETTINGS)


class FamilySurrogateError(SurrogateError):
    """A family surrogate cannot be built, loaded or evaluated as asked."""


#: families whose reference hinge point is the thin-walled shear centre
#: (`FamilySection.thin_walled_shear_centre`, milliseconds) instead of the wall's centroid:
#: the identification puts the hinges on sectionproperties' shear centre, and the downward
#: V's sits 13-58 mm from its centroid, varying with its angle and legs. From the centroid,
#: its first 10 designs' LOO put the hinges up to 11.3 mm off at the only designs of their
#: included angle (bb08, bb11), the bump toe 39 % off; the thin-walled shear centre is
#: within 0.13 mm of sectionproperties', so the RBF learns a sub-millimetre residual. The U
#: keeps the centroid (its shipped surrogate's numbers)
SHEAR_CENTRE_REFERENCE = frozenset({"down_v"})


def _ref(section: FamilySection, n: int) -> dict[str, float]:
    """Beam-theory reference values of a section for links of length L / n."""
    g = section.wall_geometry
    m = section.material
    ell = section.template.length / n
    c = 1.0 - g.Ixz**2 / (g.Ix * g.Iz)
    cx, cz = (section.thin_walled_shear_centre if section.family in SHEAR_CENTRE_REFERENCE
              else g.centroid)
    return {"kx": m.E * g.Ix * c / ell, "kz": m.E * g.Iz * c / ell,
            "kt": m.G * section.thin_walled_J() / ell, "cx": cx, "cz": cz}


def _stress_scales(section: FamilySection) -> tuple[float, np.ndarray]:
    """(twist scale [m], unit-stress scales (Mx, Mz, Vx, Vz)) of the stress model."""
    g = section.wall_geometry
    pts = section.path.sample(section.path.fine_counts()).points
    cx = float(np.max(np.abs(pts[:, 0] - g.centroid[0]))) + 0.5 * section.thickness
    cz = float(np.max(np.abs(pts[:, 1] - g.centroid[1]))) + 0.5 * section.thickness
    return section.thickness, np.array([cz / g.Ix, cx / g.Iz, 1.0 / g.area, 1.0 / g.area])


def _bending_mode(s: SurrogateSettings) -> str:
    """The bending springs keep the V's 'ratio' to E I c / l whatever `normalise` says for
    the twist ('none' stays raw): on the U's campaign, kx / kz LOO max 1.0 % / 0.32 % with the
    ratio, 60 % / 37 % as logs."""
    return "none" if s.normalise == "none" else "ratio"


def features(section: FamilySection, beam: LumpedBeam, s: SurrogateSettings) -> np.ndarray:
    """The vector the RBF interpolates for one identified beam (module docstring)."""
    r = _ref(section, beam.n)
    mode, bend = s.normalise, _bending_mode(s)
    kx = np.array([h.kx for h in beam.hinges])
    kz = np.array([h.kz for h in beam.hinges])
    top = np.array([_identified_range(h) for h in beam.hinges])
    th = top[:, None] * _fractions(s)[None, 1:]
    sec = np.array([h.twist.moment(th[i]) / th[i] for i, h in enumerate(beam.hinges)])
    pts = np.array([h.point for h in beam.hinges]) - np.array([r["cx"], 0.0, r["cz"]])
    parts = [_fwd(kx, r["kx"], bend), _fwd(kz, r["kz"], bend), top,
             _fwd(sec, r["kt"], mode).ravel(), pts.ravel()]
    if beam.hinges[0].translational is not None:
        parts.append(np.log(np.array([h.translational for h in beam.hinges])).ravel())
    parts.append(np.array([h.twist_bending for h in beam.hinges]).ravel())
    return np.concatenate(parts)


def _stress_row(section: FamilySection, st: BeamStress, normalise: bool) -> np.ndarray:
    a = st.arrays()
    tw, unit = _stress_scales(section) if normalise else (1.0, np.ones(4))
    return np.concatenate([a["angles"].ravel(), (a["twist"] / tw).ravel() * 1e-6,
                           (a["unit"] / unit[None, :, None, None]).ravel() * 1e-3,
                           a["points"].ravel()])


class FamilySurrogate:
    """RBF surrogate of one family, fitted to (name, section, identified beam) samples."""

    def __init__(self, family: str, samples: list[tuple[str, FamilySection, LumpedBeam]],
                 settings: SurrogateSettings | None = None,
                 meta: dict[str, Any] | None = None) -> None:
        # `family` is the surrogate's name: a section family's own ('u_hat', the plain U) or
        # a variant of one ('hat', the U family's hat); self.family is the section family
        self.name = family
        self.family = section_family(family)
        self.settings = s = settings or settings_for(family)
        self.meta = dict(meta or {})
        if len(samples) < 6:
            raise FamilySurrogateError(f"{len(samples)} training samples: rule 'at least 6'")
        b0 = samples[0][2]
        self.n, self.length, self.placement = b0.n, b0.length, b0.hinge_placement
        self.translational = b0.hinges[0].translational is not None
        self.material = samples[0][1].material
        for name, sec, b in samples:
            if sec.family != self.family or (b.n, b.length) != (self.n, self.length):
                raise FamilySurrogateError(f"sample {name!r}: rule 'one family, n, length'")
            if sec.material != self.material:
                raise FamilySurrogateError(f"sample {name!r}: rule 'one material'")
        # the stress model on a design-independent point subset (as the V's surrogate)
        st = [b.stress for _, _, b in samples]
        self.stress_index: list[list[int]] | None = None
        sts = [x for x in st if x is not None]
        if len(sts) == len(st) and sts[0].arrays()["points"].shape[1] > s.stress_points:
            self.stress_index = common_points(sts, s.stress_points)
            samples = [(nm, sec, b.model_copy(update={"stress": subset(x, self.stress_index)}))
                       for (nm, sec, b), x in zip(samples, sts, strict=True)]
        self.samples = samples
        self.u = np.array([normalised(self.name, sec.params.model_dump())
                           for _, sec, _ in samples])
        # the degree-1 polynomial of the RBF needs the samples to span every variable (a
        # partial campaign may not yet): refused by name, not as a singular matrix
        P = np.column_stack([np.ones(len(self.u)), self.u])
        if np.linalg.matrix_rank(P) < P.shape[1]:
            flat = [k for k, col in zip(surrogate_variables(self.name), self.u.T, strict=True)
                    if np.ptp(col) == 0.0]
            which = ", ".join(flat) or "a linear combination"
            raise FamilySurrogateError(f"training samples: rule 'they span every surrogate "
                                       f"variable' ({which} takes one value)")
        Y = np.array([features(sec, b, s) for _, sec, b in samples])
        kw = dict(kernel=s.kernel, degree=s.degree, smoothing=s.smoothing, epsilon=s.epsilon)
        # pinned as the V's fit (`Surrogate.__init__`): LAPACK's sums on two threads give
        # other last bits of the weights than on one, and a surrogate must not depend on
        # the BLAS threads of whichever caller fitted or loaded it
        with pinned_blas():
            self._rbf = RBFInterpolator(self.u, Y, **kw)
            self._srbf = None
            if all(b.stress is not None for _, _, b in samples):
                norm = s.stress_normalise == "ratio"
                Ys = np.array([_stress_row(sec, b.stress, norm) for _, sec, b in samples
                               if b.stress is not None])
                self._srbf = RBFInterpolator(self.u, Ys, **kw)
                a0 = samples[0][2].stress
                assert a0 is not None
                self._stress_proto = a0
        self.id = content_hash({"family": family, "settings": s.model_dump(),
                                "u": self.u.round(9), "y": Y.round(9)})

    # -- prediction ------------------------------------------------------------------------
    def section(self, params: dict[str, Any], material: str = "S355") -> FamilySection:
        """The family's section (rules checked; FamilyError otherwise)."""
        return make_section(self.family, params, material)

    def predict(self, section: FamilySection, *, extrapolate: bool = False) -> LumpedBeam:
        """The LumpedBeam of a section of this family (no FE). Outside the training box:
        FamilySurrogateError unless extrapolate=True (flagged in provenance)."""
        if section.family != self.family:
            raise FamilySurrogateError(f"family = {section.family!r}: rule 'the surrogate's "
                                       f"family {self.family!r}'")
        m = section.material
        if not np.allclose([m.E, m.nu, m.rho], [self.material.E, self.material.nu,
                                                 self.material.rho], rtol=1e-12, atol=0.0):
            raise FamilySurrogateError(
                f"material = {section.material_name!r} (E {m.E:.4g} Pa, nu {m.nu:g}, rho "
                f"{m.rho:g}): rule 'E, nu and density of the training material' (the FE was "
                "run for it; another material needs its own campaign)")
        p = section.params.model_dump()
        for k, v in surrogate_spec(self.name)[2].items():
            if p[k] != v:
                raise FamilySurrogateError(
                    f"{self.family}.{k} = {p[k]}: rule '== {v:g} (the {self.name!r} surrogate "
                    f"holds it fixed; this section's surrogate is {section.surrogate_name()!r})'")
        u = normalised(self.name, p)
        lo, hi = self.u.min(axis=0), self.u.max(axis=0)
        out = [(k, ui) for k, ui, a, b in zip(surrogate_variables(self.name), u, lo, hi,
                                              strict=True) if ui < a - 1e-9 or ui > b + 1e-9]
        if out and not extrapolate:
            k, _ = out[0]
            blo, bhi = box(self.name)
            i = surrogate_variables(self.name).index(k)
            a = blo[i] + 0.5 * (lo[i] + 1.0) * (bhi[i] - blo[i])
            b = blo[i] + 0.5 * (hi[i] + 1.0) * (bhi[i] - blo[i])
            raise FamilySurrogateError(f"{self.family}.{k} = {p[k]:g}: rule '{a:g} <= {k} <= "
                                       f"{b:g}' (the surrogate's training samples)")
        v = self._rbf(u[None, :])[0]
        beam = self._beam(section, v)
        beam.provenance = Provenance(
            source=SURROGATE, family=section.key(), code_version=__version__,
            beam=section.template.key(),
            surrogate=SurrogatePrediction(
                surrogate_id=self.id, normalised=u.round(12).tolist(), extrapolated=bool(out),
                training_source=self.meta.get("training_source"),
                settings=self.settings.model_dump()))
        if self._srbf is not None:
            beam.stress = self._stress(section, self._srbf(u[None, :])[0])
        return beam

    def _beam(self, section: FamilySection, v: np.ndarray) -> LumpedBeam:
        s, h, n = self.settings, self.n - 1, self.n
        r = _ref(section, n)
        mode, bend = s.normalise, _bending_mode(s)
        o = 0

        def take(k: int) -> np.ndarray:
            nonlocal o
            o += k
            return v[o - k:o]

        kx, kz = _inv(take(h), r["kx"], bend), _inv(take(h), r["kz"], bend)
        top = take(h)
        if np.any(top <= 0):
            raise FamilySurrogateError("predicted twist angle ranges <= 0: the design is too "
                                       "far from the training samples")
        grid = top[:, None] * _fractions(s)[None, :]
        g = grid.shape[1] - 1
        sec = _inv(take(h * g).reshape(h, g), r["kt"], mode)
        pts = take(3 * h).reshape(h, 3) + np.array([r["cx"], 0.0, r["cz"]])
        trans = np.exp(take(3 * h).reshape(h, 3)) if self.translational else None
        tb = take(2 * h).reshape(h, 2)
        if o != len(v):
            raise FamilySurrogateError(f"internal: feature length {len(v)} != {o}")
        hinges = []
        for i in range(h):
            mom = np.concatenate([[0.0], sec[i] * grid[i, 1:]])
            if np.any(np.diff(mom) <= 0) or not (kx[i] > 0 and kz[i] > 0):
                raise FamilySurrogateError(f"hinge {i}: predicted springs not positive or "
                                           "not increasing: the design is too far from the "
                                           "training samples")
            hinges.append(Hinge(point=pts[i].tolist(), kx=float(kx[i]), kz=float(kz[i]),
                                twist=TwistSpring(kind="table", angles=grid[i].tolist(),
                                                  moments=mom.tolist()),
                                translational=None if trans is None else trans[i].tolist(),
                                twist_bending=[float(x) for x in tb[i]]))
        gw = section.wall_geometry
        links = links_from_geometry(gw.area, gw.centroid, gw.Ix, gw.Iz, gw.Ixz,
                                    section.material.rho, section.template.length, n)
        return LumpedBeam(n=n, length=self.length, hinge_placement=self.placement,
                          links=links, hinges=hinges,
                          provenance=Provenance(source=SURROGATE, family=section.key()))

    def _stress(self, section: FamilySection, v: np.ndarray) -> BeamStress:
        a0 = self._stress_proto.arrays()
        norm = self.settings.stress_normalise == "ratio"
        tw, unit = _stress_scales(section) if norm else (1.0, np.ones(4))
        out, o = {}, 0
        for k, f in (("angles", 1.0), ("twist", 1e-6), ("unit", 1e-3), ("points", 1.0)):
            size = a0[k].size
            out[k] = v[o:o + size].reshape(a0[k].shape) / f
            o += size
        out["twist"] = out["twist"] * tw
        out["unit"] = out["unit"] * unit[None, :, None, None]
        if np.any(np.diff(out["angles"], axis=1) <= 0):
            raise FamilySurrogateError("predicted stress-table twist angles not increasing")
        return BeamStress.from_arrays(out["angles"], out["twist"], out["unit"], out["points"],
                                      a0["surfaces"].tolist(),
                                      float(self._stress_proto.end_distance),
                                      {"source": "family surrogate (interpolated stress)"})

    # -- files -----------------------------------------------------------------------------
    def save(self, path: str | Path) -> Path:
        """The surrogate (its training beams, settings, family) as one JSON file, atomic."""
        path = Path(path)
        d = {"kind": FILE_KIND, "schema_version": SCHEMA, "code_version": __version__,
             "surrogate_id": self.id, "family": self.family, "surrogate": self.name,
             "settings": self.settings.model_dump(), "meta": self.meta,
             "samples": [{"name": nm, "material": sec.material_name,
                          "params": sec.params.model_dump(),
                          "beam": b.model_dump(mode="json")}
                         for nm, sec, b in self.samples]}
        atomic_write_text(path, json.dumps(d, separators=(",", ":")) + "\n")
        path.chmod(0o644)
        return path

    @classmethod
    def fit(cls, family: str, samples: list[tuple[str, FamilySection, LumpedBeam]],
            settings: SurrogateSettings | None = None,
            meta: dict[str, Any] | None = None) -> FamilySurrogate:
        """Fit to (name, section, identified beam) samples of one family."""
        return cls(family, samples, settings, meta)

    @classmethod
    def load(cls, path: str | Path) -> FamilySurrogate:
        """Read a family surrogate file (refits the interpolant, milliseconds)."""
        try:
            raw = load_structured(Path(path), "family surrogate file", suffixes=(".json",))
        except InputError as e:
            raise FamilySurrogateError(str(e)) from None
        if not isinstance(raw, dict) or raw.get("kind") != FILE_KIND:
            raise FamilySurrogateError(f"{path}: rule 'kind == {FILE_KIND!r}' (not a family "
                                       "surrogate file)")
        if raw.get("schema_version") != SCHEMA:
            raise FamilySurrogateError(f"{path}: schema_version = "
                                       f"{raw.get('schema_version')!r}: rule '== {SCHEMA}'")
        fam = raw["family"]
        samples = [(s["name"], make_section(fam, s["params"], s["material"]),
                    LumpedBeam.model_validate(s["beam"])) for s in raw["samples"]]
        return cls.fit(str(raw.get("surrogate", fam)), samples,
                       SurrogateSettings.model_validate(raw["settings"]), raw.get("meta"))


def family_leave_one_out(family: str, samples: list[tuple[str, FamilySection, LumpedBeam]],
                         settings: SurrogateSettings | None = None
                         ) -> list[LumpedBeam | FamilySurrogateError]:
    """For each sample, the prediction of a surrogate fitted to all the others (extrapolating
    where a left-out face point is the only one at its level), or the error that refused it
    (e.g. a predicted twist curve that does not increase)."""
    out: list[LumpedBeam | FamilySurrogateError] = []
    for i in range(len(samples)):
        sur = FamilySurrogate(family, samples[:i] + samples[i + 1:], settings)
        try:
            out.append(sur.predict(samples[i][1], extrapolate=True))
        except FamilySurrogateError as e:
            out.append(e)
    return out


def twist_secant_error(pred: LumpedBeam, truth: LumpedBeam) -> float:
    """Largest relative twist-moment error over the hinges at 1/4..1 of their range."""
    e = 0.0
    for p, t in zip(pred.hinges, truth.hinges, strict=True):
        th = np.array([0.25, 0.5, 0.75, 1.0]) * _identified_range(t)
        e = max(e, float(np.max(np.abs(p.twist.moment(th) / t.twist.moment(th) - 1))))
    return e if math.isfinite(e) else math.inf


def shipped_family_path(family: str) -> Path:
    """Where the shipped surrogate of a family lives in the package data."""
    return Path(str(resources.files("twistbeam") / "data" / "families"
                    / f"{family}.surrogate.json"))


def load_shipped_family(family: str) -> FamilySurrogate | None:
    """The shipped surrogate of a family, or None if none is shipped."""
    p = shipped_family_path(family)
    return FamilySurrogate.load(p) if p.exists() else None
