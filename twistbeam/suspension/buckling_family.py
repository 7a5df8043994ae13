"""Buckling load factor of a section family's beam (today the plain U) in the lumped model:
finite strips of the family's own wall under the axial stress of each hinge state. No fitted
constant. The open V keeps its plate formula (`twistbeam.suspension.buckling`).

Per strength case, per hinge and for the load and its reverse:

1. **The wall as strips.** The family's midline (`FamilySection.path`: lines and arcs, the
   arcs as chords) cut into straight strips (`STRIPS_PER_LINE` per line, `CHORDS_PER_ARC`
   per arc), wall T [m], the family's E, nu.
2. **The stress across the wall** (compression positive, linear on each strip):
   - bending: the hinge's Mx, Mz by thin-walled beam theory about the strips' centroid
     (`buckling_strip.bending_compression`, as the V's legs);
   - warping: sigma_w = E omega_n phi'' (Vlasov), omega_n the sectorial coordinate
     normalised about the shear centre (the linear part in 1, x, z removed: `sectorial`),
     phi'' [rad/m^2] the change of the twist rate along the beam at the hinge: Vlasov's
     warping-restrained twist of the section fitted to the chain's own twist angles
     (`twist_curvature`).
     The U's ends restrain its warping strongly (K = 4.2 G J / L for the example U), so its
     roll and cornering cases carry large warping stresses at the leg tips near the ends:
     CalculiX's first mode of the roll case is there (docs/families.md). The V's plate
     formula leaves the warping out; it never governs the V.
3. **The signature curve** (`buckling_strip.strip_factors`: the whole section free, each
   wall restrained by the others as the section's stiffness gives) at `N_HALF_WAVES`
   half-wavelengths from half the narrowest flat to `MAX_HALF_WAVE_PER_WIDTH` times the
   widest (the local and distortional minima of the U lie at 1-2.5 flat widths). Its
   smallest sample is refined by a parabola in log(half-wavelength) through it and its
   neighbours. Longer half-waves (the member's lateral-torsional branch, which falls again
   beyond ~0.5 m) are not the section's: a beam loaded at its ends by the arms, with its
   moments changing sign along it, does not carry them (checked against CalculiX, which
   finds the U's first modes at the leg tips 60 mm from the tied ends).

The case's factor is the smallest over hinges and both signs; `buckling_factor` the smallest
over the cases. The stress of the hinge is taken as uniform over a half-wave (the fall of the
moments along the beam and the tied end's restraint are left out: the safe side), as are the
arms' restraint, pre-buckling deformation, residual stress, imperfections and plasticity.
Units: m, Pa, N m, rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from twistbeam.errors import InputError
from twistbeam.lumped.stress import HingeState
from twistbeam.sections import make_section
from twistbeam.sections.base import FamilySection
from twistbeam.suspension.buckling import case_states
from twistbeam.suspension.buckling_strip import (
    bending_compression,
    strip_system,
    system_factors,
)
from twistbeam.suspension.load_cases import CASE_NAMES, StressLoadCases
from twistbeam.suspension.model import SuspensionModel

#: strips per straight piece and chords per arc: the cubic strips are exact to 0.1 % at 4
#: strips on a plate (tests/test_buckling_strip.py); 3-4 per wall stay within 1 % of 8 per
#: wall on the U (tests/test_buckling_family.py), at 60 DOF for the U (the eigen-solves are
#: most of the per-design cost)
STRIPS_PER_LINE = {"web": 4}
DEFAULT_STRIPS = 3
CHORDS_PER_ARC = 2
#: chords of an arc by its part: the downward V's apex (one arc of 60-120 deg joining its two
#: legs, its only restraint) at 2 chords gives factors 2-5 % above the converged strips (12
#: per leg, 12 chords), at 4 chords within 1.1 % (bb00, bb02, bb24 of its campaign)
CHORDS_PER_ARC_PART = {"apex": 4}
N_HALF_WAVES = 10
MAX_HALF_WAVE_PER_WIDTH = 3.0
#: a hinge is skipped when its lower bound exceeds this times the best factor so far
PRUNE_MARGIN = 1.1
PRUNE_BATCH = 4


class FamilyBucklingError(InputError):
    """A section the family buckling model does not cover (a closed or varying section)."""


@dataclass(frozen=True)
class WallStrips:
    """The family's wall as straight strips: nodes (P, 2) [m] (x, z), wall t [m], E [Pa],
    nu, the normalised sectorial coordinate omega_n (P,) [m^2] at the nodes, half-wavelengths
    (nA,) [m] the signature curve is sampled at."""

    nodes: np.ndarray
    t: float
    E: float
    nu: float
    omega: np.ndarray
    half_waves: np.ndarray
    decay: float


def strip_counts(section: FamilySection) -> list[int]:
    """Strips per piece of the family's midline (module constants)."""
    return [STRIPS_PER_LINE.get(p.part, DEFAULT_STRIPS) if p.kind == "line"
            else CHORDS_PER_ARC_PART.get(p.part, CHORDS_PER_ARC) for p in section.path.pieces]


def sectorial(nodes: np.ndarray, t: float) -> np.ndarray:
    """omega_n [m^2] at the nodes of an open chain of straight strips: the warping function of
    the twist about y (u_y = -phi' omega for a rotation phi about +y, x' -> z', z' -> -x'),
    normalised so that int omega dA = int omega x dA = int omega z dA = 0 (about the shear
    centre: a change of pole adds a linear function of x and z, which is removed). Exact for
    straight strips (omega linear on each)."""
    nodes = np.asarray(nodes, float)
    d = np.diff(nodes, axis=0)
    # d(omega)/ds = z t_x - x t_z about the origin; per strip: z_mid dx - x_mid dz (exact)
    mid = 0.5 * (nodes[1:] + nodes[:-1])
    w = np.concatenate([[0.0], np.cumsum(mid[:, 1] * d[:, 0] - mid[:, 0] * d[:, 1])])
    L = np.linalg.norm(d, axis=1)
    basis = np.column_stack([np.ones(len(nodes)), nodes[:, 0], nodes[:, 1]])
    # Gram matrix of piecewise-linear functions over the strips (exact: L/6 (2 a0 b0 + ...))
    M = np.zeros((len(nodes), len(nodes)))
    for s, ls in enumerate(L):
        M[np.ix_([s, s + 1], [s, s + 1])] += t * ls / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    c = np.linalg.solve(basis.T @ M @ basis, basis.T @ M @ w)
    return w - basis @ c


def wall_strips(section: FamilySection) -> WallStrips:
    """The family's wall as strips (module docstring); refuses a closed section or one that
    varies along the beam (the strips and the warping stress assume an open prismatic one)."""
    if section.closed:
        raise FamilyBucklingError(field="family", value=section.family,
                                  rule="an open section (the finite-strip buckling model "
                                  "and its warping stress are an open prismatic wall's)")
    nodes = section.path.sample(strip_counts(section)).points
    flats = [p.size for p in section.path.pieces if p.kind == "line"]
    a = np.geomspace(0.5 * min(flats), MAX_HALF_WAVE_PER_WIDTH * max(flats), N_HALF_WAVES)
    mat, t = section.material, section.thickness
    omega = sectorial(nodes, t)
    L = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
    Iw = float((t * L * (omega[:-1] ** 2 + omega[1:] ** 2 + omega[:-1] * omega[1:])
                / 3.0).sum())  # exact for omega linear on each strip
    J = L.sum() * t**3 / 3.0 - 0.21 * t**4
    G = mat.E / (2.0 * (1.0 + mat.nu))
    return WallStrips(nodes=nodes, t=t, E=mat.E, nu=mat.nu, omega=omega, half_waves=a,
                      decay=math.sqrt(mat.E * Iw / (G * J)))


def twist_curvature(twist: np.ndarray, y: np.ndarray, decay: float, y_end: float
                    ) -> np.ndarray:
    """phi'' [rad/m^2] at the hinges: Vlasov's twist rate of a beam under a constant torque
    with its warping held at both ends (y = +-y_end [m]), phi'(y) = A (1 - cosh(y/c) /
    cosh(y_end/c)), c = `decay` [m] the section's sqrt(E Iw / (G J)), its amplitude A fitted
    by least squares to the chain's own rates theta_i / spacing (theta (..., H) [rad] at y
    (H,) [m]); phi''(y) = -A sinh(y/c) / (c cosh(y_end/c)).

    Why a fit and not differences of the chain's rates: the chain's angles carry the twist
    (their rates follow Vlasov's shape within 5 % of the largest), but not its second
    derivative near the ends, where the warping stress peaks: at the example U's end hinge
    the differences give 31 % less warping stress than CalculiX's prestress, the fit 4 %
    more (docs/families.md)."""
    y = np.asarray(y, float)
    rate = np.asarray(twist, float) / np.gradient(y)
    cosh_r, sinh_r = end_ratios(y, decay, y_end)
    shape = 1.0 - cosh_r
    A = rate @ shape / float(shape @ shape)
    return -np.asarray(A)[..., None] * sinh_r / decay


def end_ratios(y: np.ndarray, decay: float, y_end: float) -> tuple[np.ndarray, np.ndarray]:
    """cosh(y/c) / cosh(y_end/c) and sinh(y/c) / cosh(y_end/c) for |y| <= y_end, written
    with exp((|y| - y_end)/c) so that a short decay length does not overflow: a V's
    sectorial coordinate is nearly zero (its legs run through the shear centre), so its
    c = sqrt(E Iw / G J) is millimetres and y_end / c reaches hundreds (cosh overflows at
    710)."""
    a = np.abs(y) / decay
    e = np.exp(a - y_end / decay) / (1.0 + math.exp(-2.0 * y_end / decay))
    return e * (1.0 + np.exp(-2.0 * a)), np.sign(y) * e * (1.0 - np.exp(-2.0 * a))


def compression(ws: WallStrips, Mx: np.ndarray, Mz: np.ndarray, phi2: np.ndarray
                ) -> np.ndarray:
    """(H, P) axial compression [Pa] at the strip nodes of H hinges: bending of Mx, Mz
    (H,) [N m] plus the warping stress E omega_n phi'' of phi2 (H,) [rad/m^2]."""
    bend = bending_compression(ws.nodes, ws.t, Mx, Mz)
    return bend + ws.E * np.asarray(phi2, float)[:, None] * ws.omega[None, :]


def refined_minimum(a: np.ndarray, lam: np.ndarray) -> np.ndarray:
    """Smallest value of sampled signature curves lam (..., nA) at half-wavelengths a (nA,):
    the smallest sample, refined by the parabola in log(a) through it and its neighbours
    (kept only if it lies below it and between them); inf stays inf."""
    lam = np.asarray(lam, float)
    i = np.clip(np.argmin(lam, axis=-1), 1, len(a) - 2)
    x = np.log(a)
    take = np.take_along_axis
    y0, y1, y2 = (take(lam, (i + o)[..., None], axis=-1)[..., 0] for o in (-1, 0, 1))
    x0, x1, x2 = x[i - 1], x[i], x[i + 1]
    best = lam.min(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        d01, d12 = (y1 - y0) / (x1 - x0), (y2 - y1) / (x2 - x1)
        c2 = (d12 - d01) / (x2 - x0)
        xv = 0.5 * (x0 + x1) - d01 / (2.0 * c2)
        yv = y1 + d01 * (xv - x1) + c2 * (xv - x0) * (xv - x1)
    ok = np.isfinite(yv) & (c2 > 0) & (xv > x0) & (xv < x2) & (yv < best) & (yv > 0)
    return np.where(ok, yv, best)


def state_factors(ws: WallStrips, states: list[HingeState], y: np.ndarray, y_end: float,
                  prune: bool = True) -> np.ndarray:
    """(len(states),) the smallest factor over the hinges of each solved state; y (H,) the
    hinges' positions along the beam [m], y_end [m] its tied ends' distance from mid-span
    (`twist_curvature`). prune: skip the hinges that cannot govern (below:
    the same result as prune=False, in a fraction of the eigen-solves)."""
    Mx = np.stack([st.Mx for st in states])
    Mz = np.stack([st.Mz for st in states])
    phi2 = twist_curvature(np.stack([st.twist for st in states]), y, ws.decay, y_end)
    n, H = Mx.shape
    sig = compression(ws, Mx.ravel(), Mz.ravel(), phi2.ravel()).reshape(n, H, -1)
    C = strip_system(ws.nodes, ws.t, ws.E, ws.nu, ws.half_waves)
    if not prune:
        return refined_minimum(ws.half_waves, system_factors(C, sig)).min(axis=-1)
    # each C_p is positive semi-definite, so the largest eigenvalue of sum_p sigma_p C_p is at
    # most sum over the compressed nodes of sigma_p mu_max(C_p): a lower bound of every
    # sampled factor of a hinge. A hinge whose bound exceeds PRUNE_MARGIN x the state's best
    # factor so far cannot govern (the parabola refines a minimum by ~2 % at this sampling)
    cap = np.linalg.eigvalsh(C)[..., -1]  # (nA, P)
    mu_ub = np.clip(sig, 0.0, None) @ cap.T  # (n, H, nA)
    with np.errstate(divide="ignore"):
        lower = np.where(mu_ub > 0.0, 1.0 / mu_ub, np.inf).min(axis=-1)  # (n, H)
    best = np.full(n, np.inf)
    done = ~np.isfinite(lower)  # nothing compressed: inf, no solve
    while True:
        want = ~done & (lower < PRUNE_MARGIN * best[:, None])
        if not want.any():
            return best
        # per state its PRUNE_BATCH most promising hinges left, all states in one solve
        rank = np.argsort(np.where(want, lower, np.inf), axis=-1)[:, :PRUNE_BATCH]
        pick = np.zeros_like(want)
        np.put_along_axis(pick, rank, True, axis=-1)
        pick &= want
        lam = refined_minimum(ws.half_waves, system_factors(C, sig[pick]))
        rows = np.nonzero(pick)[0]
        np.minimum.at(best, rows, lam)
        done |= pick


def family_section(key: dict[str, Any]) -> FamilySection:
    """The section of a family beam's provenance key (`FamilySection.key()`: family,
    material, parameters); the cross-section only (the strips do not use the beam length)."""
    params = {k: v for k, v in key.items() if k not in ("family", "material")}
    return make_section(str(key["family"]), params, str(key.get("material", "S355")))


def family_buckling_responses(model: SuspensionModel, section: FamilySection,
                              cases: StressLoadCases | None = None,
                              states: dict[str, tuple[HingeState, HingeState]] | None = None
                              ) -> dict[str, float]:
    """`buckling_<case>_factor` per strength case and `buckling_factor` (the smallest) of a
    family beam (module docstring); empty if the beam has no stress model. `states`: per
    case its solved hinge states (the strength cases' `CaseStress.hinges`)."""
    if model.beam.stress is None:
        return {}
    cases = cases or StressLoadCases()
    states = states or {}
    ws = wall_strips(section)
    y = np.array([h.point[1] for h in model.beam.hinges])
    y_end = 0.5 * max(lk.y_end for lk in model.beam.links) - 0.5 * min(
        lk.y_start for lk in model.beam.links)
    solved = [st for c in CASE_NAMES for st in case_states(model, cases, c, states.get(c))]
    lam = state_factors(ws, solved, y, y_end).reshape(len(CASE_NAMES), 2)
    out = {f"buckling_{c}_factor": float(lam[i].min()) for i, c in enumerate(CASE_NAMES)}
    out["buckling_factor"] = min(out.values())
    if any(math.isnan(v) for v in out.values()):  # a broken state, never a silent NaN
        raise FamilyBucklingError(field="buckling_factor", value=out["buckling_factor"],
                                  rule="a positive factor or inf")
    return out
