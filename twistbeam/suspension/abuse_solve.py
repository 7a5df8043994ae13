"""Abuse states the chain solver (`ChainSuspension`) does not reach from the design position:
load continuation, and the limit point of a beam that collapses before the full abuse load.

The chain solver starts every state from the design position (`ChainSuspension._newton`),
which reaches the abuse states of nearly every design in 4-7 iterations. At extreme `axle`
layouts it does not (2 of 20 random layouts inside the case's bounds, `bench_layout`):

- **a too large step**: the full 80 mm articulation from the design overshoots and Newton
  diverges (or, on the other side, converges on a far equilibrium: 781 MPa against the
  loading path's 240 MPa; `abuse.MIRROR_REL` catches it); load continuation reaches it:
  the case's strokes and loads scaled by a load parameter 0 < lambda <= 1, each step
  started from the previous equilibrium, the step halved when Newton fails and grown by
  `GROWTH` when it succeeds (the layout measured reaches lambda = 1 in 12 steps of 5-6
  iterations); a curb-trimmed model's (`curb.TrimmedSuspension`) path starts at its trim
  state and ends at the trimmed targets (`reach`);
- **a limit point**: the continuation cannot pass a lambda* < 1 with steps down to
  `MIN_STEP` of the load: the lumped model has no equilibrium beyond lambda* of the case,
  the beam collapses (measured: the 9.4 kN kerb strike on a layout with the V opening
  downward stops at lambda* = 0.79; the tangent's determinant changes sign just before it
  and its null vector is a twist of the links near the struck end, docs/stability.md). The
  state at lambda* is kept, and the case reports lambda* (`abuse_load_factor` < 1, which
  fails the constraint `abuse_load_factor >= 1`) with its stresses at lambda*, not an error.

Convergence is the chain solver's own (`STEP_TOLERANCE`, `REFRESH_RATIO`, `MAX_ITERATIONS`),
with one addition for warm starts: a step on a fresh tangent smaller than `QUADRATIC_ACCEPT`
ends the iteration, because Newton's error after it is C s^2 with C measured below 0.2 1/m
on these states (a step of 2.4e-5 m gave a next step of 1.1e-10 m), so the error left is
below 2e-10 m even with C ten times larger: under `STEP_TOLERANCE` (1e-9 m), where the chain
solver itself stops. The state reached joins the model's state cache, so `solve` and
`hinge_state` read it as any other state.

It works on the chain solver's internals (`_residual`, `_rhs`, `_apply`, `_cache`,
`_states`, the compiled `newton_linear_step`): tests compare its states with the chain
solver's own solves of the same loads (`tests/test_abuse_solve.py`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from twistbeam.suspension import chain_kernels as kernels
from twistbeam.suspension.chain_solver import (
    MAX_ITERATIONS,
    REFRESH_RATIO,
    STEP_TOLERANCE,
    ChainSuspension,
    log_so3,
)
from twistbeam.suspension.curb import TrimmedSuspension
from twistbeam.suspension.model import WheelLoads

#: a fresh-tangent Newton step below this [m, rad] ends a warm-started iteration (docstring)
QUADRATIC_ACCEPT = 1e-5
#: continuation: the first load step, its growth after a success, its largest value [-]
FIRST_STEP, GROWTH, MAX_STEP = 0.25, 1.5, 0.5
#: continuation: a load step below this fraction of the load ends it at a limit point
MIN_STEP = 1e-3
#: continuation: a step that turns a link by more than this [rad] from the previous
#: equilibrium is refused (halved), so that the path is followed continuously: near a limit
#: point Newton can otherwise jump to a far equilibrium (measured: one with 10 deg link
#: rotations beyond the kerb strike's fold), which is not the state the loads ramp through
MAX_TURN = 0.02

State = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # X, R, lam, mu of one state


@dataclass
class Point:
    """One abuse state to solve: the `solve` path, its target (2,) [m] and loads (2, 3, 3)
    [N, N m] at full load."""

    path: dict
    targets: np.ndarray
    loads: np.ndarray


def point_of(model: ChainSuspension, path: dict) -> Point:
    """The single state of an abuse `solve` path (`abuse.abuse_paths`: one point each)."""
    t, f = model._states(path["left"], path["right"], path.get("lateral", (0.0, 0.0)),
                         path.get("ramp", 1), path.get("loads"))
    return Point(path, t[-1], f[-1])


def state_key(targets: np.ndarray, loads: np.ndarray) -> tuple:
    """The model's cache key of a state (as `ChainSuspension._solve_states` rounds it)."""
    t, f = np.round(targets, 12), np.round(loads, 9)
    return (tuple(t.tolist()), tuple(f.ravel().tolist()))


def store(model: ChainSuspension, targets: np.ndarray, loads: np.ndarray, st: State) -> None:
    """Add a solved state to the model's cache (with its hinges, as `_solve_states` does),
    at the rounded targets and loads it was solved for."""
    X, R, lam, mu = st
    h = model._hinges(X[None], R[None])
    model._cache[state_key(targets, loads)] = (X, R, lam, mu, h["om"][0], h["f"][0])


def design_state(model: ChainSuspension) -> State:
    """The design position (the start of every chain solver state)."""
    g = model.g
    return (g.X0.copy(), np.broadcast_to(np.eye(3), (g.n, 3, 3)).copy(),
            np.zeros((len(model._rig), 3)), np.zeros(2))


def newton_from(model: ChainSuspension, starts: list[State], targets: np.ndarray,
                loads: np.ndarray) -> list[State | None]:
    """Equilibria of S states from the given starts (batched as the chain solver does: every
    decision per state), None where Newton does not converge (a non-finite or a
    MAX_ITERATIONS run). targets (S, 2) [m], loads (S, 2, 3, 3)."""
    S = len(starts)
    X = np.stack([s[0] for s in starts])
    R = np.stack([s[1] for s in starts])
    lam = np.stack([s[2] for s in starts])
    mu = np.stack([s[3] for s in starts])
    lu = np.empty((S, model.N, model._ab_rows))
    piv = np.empty((S, model.N), dtype=np.int64)
    has = np.zeros(S, dtype=bool)
    last = np.full(S, np.inf)
    step = np.full(S, np.inf)
    done = np.zeros(S, dtype=bool)
    active = np.arange(S)
    for _ in range(MAX_ITERATIONS):
        if not len(active):
            break
        A = active
        fresh = ~has[A] | (step[A] > REFRESH_RATIO * last[A])
        W, cons, drv, AB = model._residual(X[A], R[A], lam[A], mu[A], targets[A], loads[A],
                                           fresh)
        r = model._rhs(W, cons, drv)
        dq = np.empty_like(r)
        F = (np.ascontiguousarray(np.swapaxes(AB, 1, 2)) if AB is not None
             else np.empty((0, model.N, model._ab_rows)))
        bad = kernels.newton_linear_step(F, fresh, A, lu, piv, model.kl, model.ku, r, dq)
        if bad >= 0:  # a singular tangent: the kernel stops there; the run fails for the
            # states from that one on (the continuation calls with one state at a time)
            A, fresh, dq = A[:bad], fresh[:bad], dq[:bad]
        has[A] = True
        model.factorizations += int(fresh.sum())
        last[A] = step[A]
        X[A], R[A], lam[A], mu[A], step[A] = model._apply(X[A], R[A], lam[A], mu[A], dq)
        model.newton_iterations += len(A)
        ok = (step[A] < STEP_TOLERANCE) | (fresh & (step[A] < QUADRATIC_ACCEPT))
        done[A[ok]] = True
        alive = np.isfinite(step[A])
        active = A[~ok & alive]
    return [(X[i], R[i], lam[i], mu[i]) if done[i] else None for i in range(S)]


def continuation(model: ChainSuspension, targets: np.ndarray, loads: np.ndarray,
                 history: list[tuple[float, State]] | None = None,
                 start: tuple[np.ndarray, np.ndarray, State] | None = None
                 ) -> tuple[float, State]:
    """(lambda*, the state at lambda*) of one state by load continuation (module docstring):
    lambda* = 1 when the full load is reached, < 1 at a limit point. The path runs from
    `start` = (its targets (2,) [m], its loads (2, 3, 3), its solved state) -- the design
    position with no load when None -- to (targets, loads), linearly in lambda.
    history: if given, every equilibrium of the path (lambda, state) is appended to it."""
    if start is None:
        t0, f0, st = np.zeros(2), np.zeros((2, 3, 3)), design_state(model)
    else:
        t0, f0, st = start
    dt, df = targets - t0, loads - f0
    lam, dl = 0.0, FIRST_STEP
    while lam < 1.0:
        nxt = min(1.0, lam + dl)
        out = newton_from(model, [st], (t0 + nxt * dt)[None], (f0 + nxt * df)[None])[0]
        if out is not None and _turn(st[1], out[1]) > MAX_TURN:
            out = None
        if out is None:
            dl *= 0.5
            if dl < MIN_STEP:
                break
            continue
        lam, st, dl = nxt, out, min(MAX_STEP, dl * GROWTH)
        if history is not None:
            history.append((lam, st))
    return lam, st


def _turn(R0: np.ndarray, R1: np.ndarray) -> float:
    """Largest rotation [rad] of a link from rotations R0 to R1 (n, 3, 3)."""
    return float(np.linalg.norm(log_so3(R1 @ np.swapaxes(R0, -1, -2)), axis=-1).max())


def reach(model: ChainSuspension | TrimmedSuspension, path: dict) -> tuple[float, dict]:
    """An abuse state the chain solver's Newton run from the design did not reach, by load
    continuation (`continuation`): (lambda*, the `solve` path of the state it stored, the
    path scaled by lambda*; the path itself when lambda* = 1).

    A curb-trimmed model (`TrimmedSuspension`: its paths run from the trim) is continued
    from its trim state towards the trimmed targets, and the state stored where the
    wrapper's `solve` of the returned path looks it up: the trim is the vehicle's rest
    state, from which the abuse load is applied (from the design position instead, the path
    would pass through states the loaded car never takes, and the state would be stored
    under the untrimmed targets, where nothing reads it)."""
    inner, start = _start(model)
    p = point_of(inner, _moved(model, path))
    factor, st = continuation(inner, p.targets, p.loads, start=start)
    scaled = scaled_path(path, factor)
    q = point_of(inner, _moved(model, scaled))  # the key the wrapper's `solve` computes
    store(inner, q.targets, q.loads, st)
    return factor, scaled


def _moved(model: ChainSuspension | TrimmedSuspension, path: dict) -> dict:
    """The path the chain solver solves for a `solve` path of `model` (moved by the trim)."""
    if not isinstance(model, TrimmedSuspension):
        return path
    return {**path, "left": model._path(0, path["left"]),
            "right": model._path(1, path["right"])}


def _start(model: ChainSuspension | TrimmedSuspension
           ) -> tuple[ChainSuspension, tuple[np.ndarray, np.ndarray, State] | None]:
    """The chain solver under `model` and the continuation's start: None (the design) for a
    chain solver, the trim state for a curb-trimmed one: its wheel-centre targets (2,) [m]
    and no applied load (the trim solve, `curb._pads`, applies none: the pads carry the curb
    load as reactions), read from the state cache where the trim put it."""
    if not isinstance(model, TrimmedSuspension):
        return model, None
    inner: ChainSuspension = model._inner
    t0, f0 = np.asarray(model.trim, float).copy(), np.zeros((2, 3, 3))
    X, R, lam, mu = inner._solve_states(t0[None], f0[None], "curb trim")[0][:4]
    return inner, (t0, f0, (X.copy(), R.copy(), lam.copy(), mu.copy()))


def scaled_path(path: dict, factor: float) -> dict:
    """A `solve` path with its strokes and loads scaled by `factor` (the state at a limit
    point, lambda* of the case's load)."""
    if factor == 1.0:
        return path

    out = dict(path)
    out["left"] = (factor * path["left"][0], factor * path["left"][1], path["left"][2])
    out["right"] = (factor * path["right"][0], factor * path["right"][1], path["right"][2])
    out["loads"] = {s: WheelLoads(contact=tuple(factor * v for v in w.contact),
                                  centre=tuple(factor * v for v in w.centre),
                                  torque=tuple(factor * v for v in w.torque))
                    for s, w in path["loads"].items()}
    return out
