"""Twist (y) spring of one hinge from its moment-angle points: Eq. 1 fit or PCHIP table.

Input: hinge angles theta_p [rad] and hinge moments M_p [N m] at the twist test's load steps.
The spring is odd in theta (a prismatic beam's twist response is: mirroring the beam about
its mid-plane turns +theta into -theta), so both branches are folded onto theta >= 0; where
both signs were loaded, the two branches are averaged at equal |M|.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import least_squares

from twistbeam.lumped.beam import TwistSpring


@dataclass(frozen=True)
class FitResidual:
    """Residual of a spring against the FE points, relative to the largest FE moment.

    rms, max: RMS and largest |M_spring(theta_p) - M_p| / max|M_p| over the points [-].
    """

    rms: float
    max: float

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def fold_points(theta: np.ndarray, moment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Points (x >= 0, f >= 0) sorted by x, starting with (0, 0), duplicates merged.

    theta [rad], moment [N m] (any signs, the unloaded state may be included). Points with
    theta M < 0 (a hinge turning against its moment) raise: that is not a spring.
    """
    th = np.asarray(theta, float).ravel()
    m = np.asarray(moment, float).ravel()
    if th.shape != m.shape:
        raise ValueError("theta and moment: rule 'same length'")
    bad = (th * m < 0) & (np.abs(m) > 1e-9 * max(np.abs(m).max(), 1e-300))
    if np.any(bad):
        raise ValueError(f"hinge turns against its moment at {int(bad.sum())} load steps "
                         f"(theta {th[bad][:3]} rad, M {m[bad][:3]} N m): rule 'theta M >= 0'")
    keep = np.abs(m) > 0
    x, f = np.abs(th[keep]), np.abs(m[keep])
    # average the two branches at equal |M| (loads are usually symmetric +-M)
    key = np.round(f / f.max(), 9)
    ux = []
    uf = []
    for kv in np.unique(key):
        s = key == kv
        ux.append(x[s].mean())
        uf.append(f[s].mean())
    ux, uf = np.asarray(ux), np.asarray(uf)
    order = np.argsort(ux)
    ux, uf = ux[order], uf[order]
    if np.any(np.diff(ux) <= 0) or np.any(np.diff(uf) <= 0):
        raise ValueError("hinge moment-angle points are not strictly increasing: rule "
                         "'a twist spring is monotone'")
    return np.concatenate([[0.0], ux]), np.concatenate([[0.0], uf])


def residual(spring: TwistSpring, x: np.ndarray, f: np.ndarray) -> FitResidual:
    """Residual of `spring` on the points (x, f)."""
    r = (spring.moment(x) - f) / np.abs(f).max()
    return FitResidual(rms=float(np.sqrt(np.mean(r**2))), max=float(np.abs(r).max()))


def table_spring(x: np.ndarray, f: np.ndarray) -> TwistSpring:
    """The 'table' spring: PCHIP through the folded points."""
    return TwistSpring(kind="table", angles=[float(v) for v in x], moments=[float(v) for v in f])


def _columns(q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Eq. 1 is linear in (k, a) for fixed (b, c1, c2): its two columns at x."""
    b, c1, d = q
    w = np.clip((x - c1) / d, 0.0, 1.0)
    return np.column_stack([(1.0 - w) * x, w * np.power(x, b)])


def _ka(q: np.ndarray, x: np.ndarray, f: np.ndarray) -> np.ndarray:
    from scipy.optimize import nnls

    return nnls(_columns(q, x), f)[0]


def fit_eq1(x: np.ndarray, f: np.ndarray) -> tuple[TwistSpring, FitResidual]:
    """Least-squares fit of Eq. 1 (k, a, b, c1, c2) to the folded points.

    Variable projection: for fixed (b, c1, c2) the curve is linear in (k, a), solved by
    non-negative least squares; (b, c1, d = c2 - c1) by bounded least squares from several
    starts (the kinks make the problem non-convex). Constraints 0 < c1 < c2, k > 0, a > 0
    hold by construction (k, a floored at 1e-12 of the scale). Residual relative to the
    largest moment, so every design is fitted alike.
    """
    x = np.asarray(x, float)
    f = np.asarray(f, float)
    xm, fm = x.max(), f.max()
    if len(x) < 4:
        raise ValueError(f"Eq. 1 fit: {len(x)} points: rule 'at least 4 points incl. (0, 0)'")
    xs, fs = x / xm, f / fm  # scaled problem: k, a ~ 1
    top = xs > 0.4
    b0 = float(np.polyfit(np.log(xs[top]), np.log(fs[top]), 1)[0]) if top.sum() >= 2 else 1.0
    b0 = float(np.clip(b0, 0.6, 4.0))
    lb = np.array([0.3, 1e-6, 1e-6])
    ub = np.array([8.0, 2.0, 4.0])
    best = None
    for c1, c2f in ((0.1, 3.0), (0.3, 2.0), (0.05, 6.0), (0.5, 1.6)):
        q0 = np.clip(np.array([b0, c1, min(c1 * c2f, 1.5) - c1]), lb * 1.01, ub * 0.99)
        sol = least_squares(lambda q: _columns(q, xs) @ _ka(q, xs, fs) - fs, q0,
                            bounds=(lb, ub), xtol=1e-10, ftol=1e-10, max_nfev=400)
        if best is None or sol.cost < best.cost:
            best = sol
    b, c1, d = best.x
    k, a = np.maximum(_ka(best.x, xs, fs), 1e-12)
    spring = TwistSpring(kind="eq1", k=float(k * fm / xm), a=float(a * fm / xm**b), b=float(b),
                         c1=float(c1 * xm), c2=float((c1 + d) * xm))
    return spring, residual(spring, x, f)


def invert(spring: TwistSpring, moment: np.ndarray, theta_max: float) -> np.ndarray:
    """Hinge angle [rad] at which `spring` carries `moment` [N m] (odd; bisection).

    theta_max: an angle the answer is known not to exceed in magnitude (the bracket is
    widened if needed). Assumes a monotone spring (checked on the bracket).
    """
    m = np.asarray(moment, float)
    target = np.abs(m)
    hi = np.full_like(target, theta_max)
    for _ in range(60):
        short = spring.moment(hi) < target
        if not np.any(short):
            break
        hi = np.where(short, 2 * hi, hi)
    lo = np.zeros_like(target)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        below = spring.moment(mid) < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.sign(m) * 0.5 * (lo + hi)
