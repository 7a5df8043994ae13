"""Live evaluation of one design for the app: beam model -> LumpedBeam -> K&C (the chain
solver of `KCSettings.solver` by default, Exudyn the reference; docs/performance.md).

One `DesignEngine` per server holds the beam model (the shipped surrogate by default), the
suspension template, the K&C settings and one `SuspensionModel` that is reused for every
design (`SuspensionModel.update`, no rebuild), so a slider change costs one surrogate
prediction (~2 ms) and three static solves (~25 ms). Dash serves callbacks from several
threads; the Exudyn model is not thread-safe, so every solve holds the engine's lock.
All values SI.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from twistbeam.design import DESIGN_SPACE, Design, DesignSpace
from twistbeam.errors import InputError
from twistbeam.executor import pinned_blas
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.metrics import checked
from twistbeam.surrogate import load_shipped
from twistbeam.suspension.abuse import abuse_responses
from twistbeam.suspension.chain_solver import ChainSuspension
from twistbeam.suspension.evaluation import prefetch_evaluation
from twistbeam.suspension.kc import (
    KCSettings,
    LateralResult,
    StrokeResult,
    lateral_force,
    opposite_stroke,
    responses_from,
    suspension_model,
)
from twistbeam.suspension.layout import Layout, apply_layout
from twistbeam.suspension.load_cases import resolve_load_cases
from twistbeam.suspension.model import SIDES, SuspensionModel
from twistbeam.suspension.rig import run_suite
from twistbeam.suspension.stress import stress_responses
from twistbeam.suspension.template import SuspensionTemplate, baseline_template

BeamModel = Callable[[Design], LumpedBeam]


def shipped_beam_model() -> tuple[BeamModel, str]:
    """The shipped FE-trained surrogate's predict, with its name (raises SurrogateError)."""
    sur = load_shipped()
    return sur.predict, f"shipped surrogate ({sur.meta.get('samples', '?')} FE samples)"


@dataclass
class DesignResult:
    """One evaluated design: its beam, opposite-stroke and lateral tests, scalar responses
    (float fields of `Responses`, units in the names)."""

    design: Design
    beam: LumpedBeam
    stroke: StrokeResult
    lateral: LateralResult
    responses: dict[str, float]


@dataclass
class PoseState:
    """Solved pose of the suspension: per arm and per beam link the node position [m] and
    rotation matrix (3, 3), and the node reference positions they move from [m]."""

    stroke: float  # left wheel-centre stroke [m] (right: -stroke for roll, +stroke parallel)
    mode: str
    arm_pos: dict[str, np.ndarray]
    arm_rot: dict[str, np.ndarray]
    arm_ref: dict[str, np.ndarray]
    link_pos: np.ndarray  # (n, 3)
    link_rot: np.ndarray  # (n, 3, 3)
    link_ref: np.ndarray  # (n, 3)


class DesignEngine:
    """Evaluates designs for the app (see the module docstring)."""

    def __init__(self, beam_model: BeamModel | None = None, model_name: str | None = None,
                 template: SuspensionTemplate | None = None,
                 settings: KCSettings | None = None, space: DesignSpace = DESIGN_SPACE,
                 cache_size: int = 64) -> None:
        if beam_model is None:
            beam_model, model_name = shipped_beam_model()
        self.beam_model = beam_model
        self.model_name: str = model_name or str(getattr(beam_model, "__name__",
                                                         "custom beam model"))
        self.template = template or baseline_template()
        self.vehicle = self.template  # the vehicle's own layout (`set_layout` None)
        self.layout: Layout | None = None
        self.settings = settings or KCSettings()
        self.space = space
        self._lock = threading.Lock()
        self._model: SuspensionModel | None = None
        # the Exudyn model the 3-D pose is read from when the K&C runs on the chain solver
        # (it has no multibody system to read the bodies of)
        self._pose_model: SuspensionModel | None = None
        self._cache: OrderedDict[tuple, DesignResult] = OrderedDict()
        self._cache_size = cache_size
        self.baseline = self.evaluate(space.baseline())

    def switch(self, template: SuspensionTemplate, beam_model: BeamModel,
               model_name: str) -> None:
        """Use another vehicle and beam model from now on (a new multibody model and
        baseline; nothing cached from the old vehicle survives)."""
        with self._lock:
            self.template = self.vehicle = template
            self.layout = None
            self.beam_model = beam_model
            self.model_name = model_name
            self._model = None
            self._pose_model = None
            self._cache.clear()
        self.baseline = self.evaluate(self.space.baseline())

    def set_layout(self, layout: Layout | None) -> None:
        """Evaluate the designs from now on with `layout` applied to the vehicle
        (`twistbeam.suspension.layout.apply_layout`; None: the vehicle's own layout). The
        baseline stays the vehicle's own design; cached results of another layout go."""
        given = layout.given() if layout is not None else {}
        with self._lock:
            if given == (self.layout.given() if self.layout is not None else {}):
                return
            self.template = apply_layout(self.vehicle, layout) if given else self.vehicle
            self.layout = layout if given else None
            self._model = None
            self._pose_model = None
            self._cache.clear()

    # -- evaluation --------------------------------------------------------------------------
    def _use(self, beam: LumpedBeam) -> SuspensionModel:
        if self._model is None:
            # the solver `evaluate_responses` uses (KCSettings.solver: the chain solver by
            # default), so that the app shows the library's numbers to the last bit
            self._model = suspension_model(self.template, beam, self.settings)
        else:
            self._model.update(beam)
        cases = None
        if self.settings.strength is not None and beam.stress is not None:
            cases = resolve_load_cases(self.settings.strength, self.template.strength)
        # all states of the evaluation in one batched solve, by the library's own path: if
        # the abuse states do not converge in it, the batch runs without them and
        # `abuse_responses` reaches them by continuation (or finds the limit load)
        prefetch_evaluation(self._model, self.settings, cases, self.template)
        return self._model

    def _use_for_pose(self, beam: LumpedBeam) -> SuspensionModel:
        """The Exudyn model of the vehicle with `beam` (the K&C's own if it is Exudyn's)."""
        if self.settings.solver == "exudyn":
            return self._use(beam)
        if self._pose_model is None:
            self._pose_model = SuspensionModel(self.template, beam,
                                               contact_drop=self.settings.contact_drop)
        else:
            self._pose_model.update(beam)
        return self._pose_model

    def _with_stress(self, r, model: SuspensionModel) -> dict:
        """The responses as a dict, with the beam stresses of the strength load cases when the
        beam has a stress model (as `evaluate_responses` does)."""
        if self.settings.strength is not None and model.beam.stress is not None:
            # the vehicle file's amplitudes count, as in `evaluate_responses` (docs/stress.md)
            cases = resolve_load_cases(self.settings.strength, model.template.strength)
            r = r.model_copy(update=stress_responses(model, cases))
        if self.settings.abuse is not None and model.beam.stress is not None:
            # the library's abuse evaluation: the states read back from the batch, the
            # mirror check and the load continuation (`twistbeam.suspension.abuse`)
            r = r.model_copy(update=checked(abuse_responses(model, self.settings.abuse)))
        return r.model_dump()

    def evaluate(self, design: Design) -> DesignResult:
        """The design's beam, K&C tests and responses (cached per design)."""
        key = tuple(design.key().values())
        with self._lock:
            hit = self._cache.get(key)
            if hit is not None:
                self._cache.move_to_end(key)
                return hit
            with pinned_blas():  # the bytes of every other execution mode
                beam = self.beam_model(design)
                model = self._use(beam)
                stroke = opposite_stroke(model, self.settings)
                lateral = lateral_force(model, self.settings)
                r = self._with_stress(responses_from(beam, stroke, lateral, self.settings),
                                      model)
            res = DesignResult(design, beam, stroke, lateral,
                               {k: float(v) for k, v in r.items()
                                if isinstance(v, float) and not isinstance(v, bool)})
            self._cache[key] = res
            if len(self._cache) > self._cache_size:
                self._cache.popitem(last=False)
            return res

    def evaluate_beam(self, beam: LumpedBeam) -> tuple[StrokeResult, dict[str, float]]:
        """K&C of a given beam (e.g. one identified from FE) in the same suspension."""
        with self._lock, pinned_blas():
            model = self._use(beam)
            stroke = opposite_stroke(model, self.settings)
            lateral = lateral_force(model, self.settings)
            r = self._with_stress(responses_from(beam, stroke, lateral, self.settings), model)
        return stroke, {k: float(v) for k, v in r.items()
                        if isinstance(v, float) and not isinstance(v, bool)}

    def rig(self, result: DesignResult, name: str = "design"):
        """The full K&C rig suite (`twistbeam.suspension.rig.run_suite`) of the design's beam
        in this vehicle, on a model of its own (the lock keeps Exudyn to one solve at a
        time)."""
        with self._lock:
            return run_suite(result.beam, self.template, self.settings, name=name)

    def _chain_pose(self, beam: LumpedBeam, stroke: float, mode: str) -> PoseState:
        """The pose by the chain solver, for a vehicle the Exudyn reference does not model
        (`needs_chain_solver`: a junction, stops, a spring table, a curb, a progressive
        bush) and for the K&C's own chain model; from the design position, as the Exudyn
        pose."""
        own: object = self._model
        if type(own) is ChainSuspension and own.template is self.template:
            m = own
            if m.beam is not beam:
                m.update(beam)
        else:
            # a curb trim's model (`TrimmedSuspension`) strokes from the trim, not from the
            # design position: a model of its own
            m = ChainSuspension(self.template, beam, contact_drop=self.settings.contact_drop)
        sign = -1.0 if mode == "opposite" else 1.0
        # each state's Newton run starts at the design position and does not depend on the
        # states solved with it (`ChainSuspension._newton`): the K&C model's own (a stroke on
        # the opposite-stroke grid is already solved) is the same equilibrium, to the bit,
        # as a fresh model's
        raw = m.solve((stroke, 0.0, 1), (sign * stroke, 0.0, 1),
                      test=f"{mode} stroke {stroke * 1e3:.0f} mm")
        X, R, X0 = m.link_poses()
        ref = {s: np.asarray(self.template.sides[s].wheel_centre, float) for s in SIDES}
        return PoseState(stroke, mode, {s: raw.position[s][-1] for s in SIDES},
                         {s: raw.rotation[s][-1] for s in SIDES}, ref, X, R, X0)

    def pose(self, result: DesignResult, stroke: float, mode: str = "opposite") -> PoseState:
        """Solve the suspension with the design's beam at a wheel stroke [m] ('opposite':
        left +s, right -s, i.e. roll; 'parallel': both +s) and read every body's pose: by
        the K&C's solver (the chain solver by default: its model of the design has the
        equilibria of the K&C tests already; Exudyn with `KCSettings.solver` 'exudyn')."""
        if mode not in ("opposite", "parallel"):
            raise InputError(f"mode = {mode!r}: rule 'opposite or parallel'")
        with self._lock:
            if self.settings.solver != "exudyn":
                return self._chain_pose(result.beam, stroke, mode)
            return self._exudyn_pose(result.beam, stroke, mode)

    def exudyn_pose(self, result: DesignResult, stroke: float,
                    mode: str = "opposite") -> PoseState:
        """The pose by the Exudyn reference (the multibody model's bodies), whatever the
        K&C's solver (a check of `pose`)."""
        if mode not in ("opposite", "parallel"):
            raise InputError(f"mode = {mode!r}: rule 'opposite or parallel'")
        with self._lock:
            return self._exudyn_pose(result.beam, stroke, mode)

    def _exudyn_pose(self, beam: LumpedBeam, stroke: float, mode: str) -> PoseState:
        import exudyn as exu  # lazy: Exudyn, for the multibody reference only

        ovt = exu.OutputVariableType
        model = self._use_for_pose(beam)
        # elastic and quasi-static: the pose does not depend on the load path, so 10 mm
        # load steps are enough (the solver retries with a gentler ramp if needed)
        ramp = max(1, math.ceil(abs(stroke) / 0.01))
        sign = -1.0 if mode == "opposite" else 1.0
        model.solve((stroke, 0.0, 1), (sign * stroke, 0.0, 1), ramp=ramp,
                    test=f"{mode} stroke {stroke * 1e3:.0f} mm")
        mbs = model.mbs
        arm_pos, arm_rot, arm_ref = {}, {}, {}
        for name in SIDES:
            node = model.arm_nodes[name]
            arm_pos[name] = np.asarray(mbs.GetNodeOutput(node, ovt.Position))
            arm_rot[name] = np.asarray(mbs.GetNodeOutput(node, ovt.RotationMatrix)
                                       ).reshape(3, 3)
            arm_ref[name] = np.asarray(self.template.sides[name].wheel_centre, float)
        nodes = model.chain.nodes
        link_pos = np.array([mbs.GetNodeOutput(n, ovt.Position) for n in nodes])
        link_rot = np.array([np.reshape(mbs.GetNodeOutput(n, ovt.RotationMatrix), (3, 3))
                             for n in nodes])
        origin = np.asarray(self.template.beam_origin, float)
        # the link nodes sit at the mass centres of the beam last placed (`_built_links`)
        link_ref = np.array([origin + np.asarray(lk.com) for lk in model._built_links])
        return PoseState(stroke, mode, arm_pos, arm_rot, arm_ref, link_pos, link_rot, link_ref)
