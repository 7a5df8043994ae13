"""The two injectable models of an evaluation: beam model and responses model.

One evaluation is design -> beam model -> LumpedBeam -> responses model -> responses. Both are
built by zero-argument *factories* so that each worker process builds its own (the multibody
model is not picklable) and reuses it for every design it evaluates:

- beam model, ``Callable[[Design], LumpedBeam]``, named:
  ``surrogate`` -- the shipped RBF surrogate (`twistbeam.surrogate.load_shipped().predict`),
  the production model; ``theory`` -- `twistbeam.lumped.theory.theory_lumped_beam`, thin-walled
  beam theory, no FE (slower, ~0.15 s per design, because it runs sectionproperties);
  ``fe`` -- `twistbeam.lumped.identify`, the lumped model identified from the design's own
  nonlinear FE (minutes per design; used to verify picks).
- responses model, ``Callable[[LumpedBeam], dict[str, float]]``, named ``kc`` -- the Exudyn
  K&C tests, `twistbeam.suspension.evaluate_responses`.

Factories are module-level callables (picklable by reference). Tests inject their own.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from twistbeam.design import Design, DesignError
from twistbeam.lumped.beam import LumpedBeam

BeamModel = Callable[[Design], LumpedBeam]
ResponsesModel = Callable[[LumpedBeam], Mapping[str, float]]
BeamModelFactory = Callable[[], BeamModel]
ResponsesFactory = Callable[[], ResponsesModel]

BEAM_MODEL_NAMES = ("surrogate", "theory", "fe")


class ModelUnavailableError(DesignError):
    """A named model cannot be built (e.g. no shipped surrogate); the message says why."""


def surrogate_beam_model() -> BeamModel:
    """The shipped surrogate's predict (production beam model)."""
    try:
        from twistbeam.surrogate import load_shipped  # type: ignore[attr-defined]
    except ImportError as e:
        raise ModelUnavailableError(
            f"--beam-model surrogate: twistbeam.surrogate is not available "
            f"({e}); use --beam-model theory"
        ) from None
    try:
        sur = load_shipped()
    except (OSError, ValueError) as e:
        raise ModelUnavailableError(
            f"--beam-model surrogate: no shipped surrogate ({e}); use --beam-model theory"
        ) from None
    return sur.predict


def theory_beam_model() -> BeamModel:
    """Thin-walled beam theory (no FE), `theory_lumped_beam` with its defaults (n = 24)."""
    from twistbeam.lumped.theory import theory_lumped_beam

    return theory_lumped_beam


def fe_beam_model() -> BeamModel:
    """The lumped model identified from the design's own nonlinear FE (slow; cached by FE)."""
    try:
        from twistbeam.lumped import identify  # type: ignore[attr-defined]
    except ImportError as e:
        raise ModelUnavailableError(
            f"--beam-model fe: twistbeam.lumped.identify is not available ({e})"
        ) from None
    return identify


BEAM_MODEL_FACTORIES: dict[str, BeamModelFactory] = {
    "surrogate": surrogate_beam_model,
    "theory": theory_beam_model,
    "fe": fe_beam_model,
}


def beam_model_factory(name: str) -> BeamModelFactory:
    """Factory of a named beam model ('surrogate', 'theory', 'fe')."""
    try:
        return BEAM_MODEL_FACTORIES[name]
    except KeyError:
        raise ModelUnavailableError(
            f"--beam-model = {name!r}: rule 'one of {', '.join(BEAM_MODEL_NAMES)}'"
        ) from None


def responses_as_dict(r: Any) -> dict[str, float]:
    """Float fields of a Responses object (pydantic model or mapping) as a plain dict."""
    if hasattr(r, "model_dump"):
        r = r.model_dump()
    return {
        k: float(v)
        for k, v in dict(r).items()
        if isinstance(v, int | float) and not isinstance(v, bool)
    }


@dataclass
class KCResponses:
    """The K&C responses of the baseline suspension (Exudyn), `evaluate_responses` per beam."""

    template: Any = None
    settings: Any = None

    def __call__(self, beam: LumpedBeam) -> dict[str, float]:
        from twistbeam.suspension import evaluate_responses  # type: ignore[attr-defined]

        return responses_as_dict(evaluate_responses(beam, self.template, self.settings))


def kc_responses() -> ResponsesModel:
    """Factory of the K&C responses model (fails clearly if branch kc is not merged)."""
    try:
        from twistbeam.suspension import evaluate_responses  # type: ignore[attr-defined]  # noqa: F401
    except ImportError as e:
        raise ModelUnavailableError(
            f"responses model 'kc': twistbeam.suspension.evaluate_responses is not available ({e})"
        ) from None
    return KCResponses()


def kc_stroke_curves(template: Any = None, settings: Any = None):
    """Callable LumpedBeam -> opposite-stroke curves of the left wheel, or None without kc.

    Curves (arrays over the stroke grid): stroke_mm (left wheel, + bump; right wheel -s),
    toe_deg (+ toe-in), camber_deg (+ top out), spindle_x_mm (+ forward).
    """
    try:
        from twistbeam.suspension import (  # type: ignore[attr-defined]
            KCSettings,
            SuspensionModel,
            opposite_stroke,
        )
        from twistbeam.suspension.template import baseline_template  # type: ignore
    except ImportError:
        return None

    def curves(beam: LumpedBeam) -> dict:
        import numpy as np

        st = settings or KCSettings()
        model = SuspensionModel(template or baseline_template(), beam,
                                contact_drop=st.contact_drop)
        res = opposite_stroke(model, st)
        left = res.wheels["left"]
        return {"stroke_mm": np.asarray(res.stroke) * 1e3,
                "toe_deg": np.degrees(left.toe), "camber_deg": np.degrees(left.camber),
                "spindle_x_mm": np.asarray(left.spindle_x) * 1e3}

    return curves
