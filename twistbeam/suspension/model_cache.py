"""One static model per process and vehicle, reused from design to design (`cached_model`).

Building a model per design repeats what depends on the vehicle only: the chain solver's
packed ground springs and its band index maps (`ChainSuspension._setup` keeps them while the
template object is the same), the Exudyn model's recorded functions. The design evaluation
(`twistbeam.suspension.evaluation`) and the rig suite (`twistbeam.suspension.rig`) share
these slots: a slot's model is moved to the next design by `update(beam, template)`, which
gives the same equilibria as a new model (every state is solved from the design position;
`tests/test_rig.py` compares them).

Slots are keyed by the template without its layout fields (`layout_free_key`: a layout change
is set in the slot's model in place), the contact drop and the solver; the same template
object as the slot's last skips the key's hash (~0.2 ms). At most `MAX_SLOTS` slots are kept
(the tolerance study runs the rig on many sampled vehicles): the oldest is dropped. The
slots are per thread: a model is used by one caller at a time (the web app serves requests
from several threads, each engine under its own lock).
"""

from __future__ import annotations

import threading

from twistbeam.io import content_hash
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.suspension.kc import KCSettings, suspension_model
from twistbeam.suspension.layout import layout_free_key
from twistbeam.suspension.model import SuspensionModel
from twistbeam.suspension.template import SuspensionTemplate, baseline_template

MAX_SLOTS = 8

class _Slots(threading.local):
    """This thread's models by key, and the last (template object, contact drop, solver)
    asked for with its key."""

    def __init__(self) -> None:
        self.models: dict[str, SuspensionModel] = {}
        self.last: tuple[SuspensionTemplate, float, str, str] | None = None


_SLOTS = _Slots()


def _key(template: SuspensionTemplate, settings: KCSettings) -> str:
    drop, solver = float(settings.contact_drop), str(settings.solver)
    last = _SLOTS.last
    if last is not None and last[0] is template and last[1:3] == (drop, solver):
        return last[3]
    key = content_hash({"t": layout_free_key(template), "drop": drop, "solver": solver})
    _SLOTS.last = (template, drop, solver, key)
    return key


def cached_model(beam: LumpedBeam, template: SuspensionTemplate,
                 settings: KCSettings) -> SuspensionModel:
    """This thread's model of `template` with `settings`' solver and contact drop, set to
    `beam` (built on first use, then moved by `update`)."""
    key = _key(template, settings)
    models = _SLOTS.models
    model = models.get(key)
    if model is None:
        while len(models) >= MAX_SLOTS:
            models.pop(next(iter(models)))
        model = models[key] = suspension_model(template, beam, settings)
    else:
        model.update(beam, template)
    return model


_BASELINE: list[SuspensionTemplate] = []


def baseline_vehicle() -> SuspensionTemplate:
    """The shipped baseline vehicle, read once per process (the callers do not change their
    template; reading and validating the file per design cost ~1 ms)."""
    if not _BASELINE:
        _BASELINE.append(baseline_template())
    return _BASELINE[0]
