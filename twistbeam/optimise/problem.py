"""The optimisation problem: normalised design -> (f1 mass, f2 deviation), evaluated in parallel.

Variables: the free variables of the case normalised to [-1, 1] over their bounds
(`twistbeam.optimise.variables.DesignVectorSpace`; default the four section variables L_upper,
L_lower, T, R over `twistbeam.design.DESIGN_SPACE`). A vector splits into the section `Design`
(-> beam model) and the `Layout` (-> the responses model, which applies it to the vehicle).
Objectives (paper Eqs. 3-4): f1 = beam mass `LumpedBeam.mass` [kg],
f2 = sum_i w_i |r_i - target_i| [-] (`ResolvedCase.f2`).

Workers compute the *raw* evaluation (mass and responses) with their own beam model and
responses model, built once per process from picklable factories (`models.py`); the parent
turns raw evaluations into objectives. Raw evaluations are cached by the design (and
appended to a JSONL file when given), so an interrupted run resumes by replaying the cache:
a seeded NSGA-II asks for the same designs again.

Infeasible geometry: every design inside the design box (docs/conventions.md §3) is feasible
(`box_is_feasible` proves it on the binding corners), but if a design is infeasible or its
evaluation fails (model error, solver failure), it is not dropped silently: it gets the
constraint value g = 1 > 0 (pymoo treats g <= 0 as feasible; NSGA-II's constrained
domination ranks it behind every feasible design), objectives set to `PENALTY`, and the error
is kept in the record and counted in the report.
"""

from __future__ import annotations

import functools
import json
import math
import os
import pickle
import re
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from pymoo.core.problem import Problem

from twistbeam import __version__
from twistbeam.codehash import fingerprint
from twistbeam.design import DESIGN_SPACE, BeamTemplate, Design, DesignError, DesignSpace
from twistbeam.executor import (
    ClusterError,
    Executor,
    open_executor,
    pinned_blas,
    pinned_call,
)
from twistbeam.interrupt import raise_if_stopped, stop_requested
from twistbeam.io import content_hash
from twistbeam.optimise.cases import ResolvedCase
from twistbeam.optimise.models import (
    BeamModel,
    BeamModelFactory,
    ResponsesFactory,
    ResponsesModel,
    responses_as_dict,
)
from twistbeam.optimise.variables import DesignVectorSpace, default_space

PENALTY = 1.0e6  # objective value of a failed / infeasible evaluation


@dataclass
class RawEvaluation:
    """What a worker computes for one design: mass [kg], responses (unit in each name)."""

    u: list[float]
    mass_kg: float = math.nan
    responses: dict[str, float] = field(default_factory=dict)
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


@dataclass
class Evaluation:
    """One evaluated design with its objectives. u: the free variables normalised;
    design_mm: the four section variables [mm]; layout: the free layout variables [their
    units, named]."""

    u: list[float]
    design_mm: dict[str, float]
    mass_kg: float
    responses: dict[str, float]
    f1: float
    f2: float
    terms: list[float]
    feasible: bool
    error: str | None = None
    # the case's constraints (twistbeam.optimise.constraints): relative violation g (<= 0
    # satisfied) and margin in the response's unit (>= 0 satisfied), per constraint
    constraint_g: list[float] = field(default_factory=list)
    margins: list[float] = field(default_factory=list)

    @property
    def satisfied(self) -> bool:
        """A valid evaluation that satisfies every constraint of the case."""
        return self.feasible and all(g <= 0.0 for g in self.constraint_g)
    layout: dict[str, float] = field(default_factory=dict)  # free layout variables [units]

    def as_dict(self) -> dict:
        return asdict(self)


def design_of(u: Sequence[float], space: DesignSpace = DESIGN_SPACE) -> Design:
    """Physical design of normalised variables (raises DesignError if infeasible)."""
    return space.from_normalised(np.asarray(u, dtype=float))


def box_is_feasible(space: DesignSpace = DESIGN_SPACE,
                    template: BeamTemplate | None = None) -> bool:
    """True if every design in the box satisfies the geometric rules of docs/conventions.md §3.

    The rules are 'T < R' and 'R / tan(half angle) + margin <= each leg'; both are monotone in
    each variable, so the binding designs are the corners (max T, min R) and (max R, min legs).
    """
    template = template or BeamTemplate()
    lo, hi = space.lower, space.upper
    tangent = hi[3] / math.tan(template.half_angle)
    return bool(hi[2] < lo[3] and tangent + template.min_straight <= min(lo[0], lo[1]))


class Evaluator:
    """Raw evaluation of designs with one beam model and one responses model (one process).

    space: the design-vector space (default: the four section variables). When it has layout
    variables, the responses model is called as ``responses_model(beam, layout)``.
    """

    def __init__(self, beam_model: BeamModel, responses_model: ResponsesModel,
                 space: DesignVectorSpace | None = None) -> None:
        self.beam_model = beam_model
        self.responses_model = responses_model
        self.space = space or default_space()

    def beam(self, u: Sequence[float]):
        return self.beam_model(self.space.split(u)[0])

    def __call__(self, u: Sequence[float]) -> RawEvaluation:
        uu = [float(v) for v in u]
        try:
            design, layout = self.space.split(uu)
            beam = self.beam_model(design)
            if self.space.has_layout:
                resp = responses_as_dict(self.responses_model(beam, layout))  # type: ignore[call-arg]  # with layout: (beam, layout)
            else:
                resp = responses_as_dict(self.responses_model(beam))
            bad = [k for k, v in resp.items() if not math.isfinite(v)]
            if bad:
                return RawEvaluation(uu, beam.mass, resp, f"non-finite responses {bad}")
            return RawEvaluation(uu, float(beam.mass), resp)
        except DesignError as e:
            return RawEvaluation(uu, error=f"infeasible design: {e}")
        except Exception as e:  # a solver failure must not kill the whole run; it is reported
            # ... unless it is a Ctrl-C that a native solver (Exudyn) turned into an error:
            # the design did not fail, the run was stopped
            raise_if_stopped()
            return RawEvaluation(uu, error=f"{type(e).__name__}: {e}")


# Each worker process builds the models of a (beam, responses) factory pair once and reuses
# them for every chunk it evaluates (the multibody model is not picklable, and building the
# surrogate costs a second): keyed by the pickled factories.
_WORKER_EVALUATORS: dict[bytes, Evaluator] = {}


def _eval_chunk(task: tuple[BeamModelFactory, ResponsesFactory, DesignVectorSpace | None,
                            list[list[float]]]) -> list[RawEvaluation]:
    """Raw evaluations of a chunk of designs in a worker process (local pool or Dask)."""
    beam_factory, responses_factory, space, U = task
    key = pickle.dumps((beam_factory, responses_factory, space))
    ev = _WORKER_EVALUATORS.get(key)
    if ev is None:
        ev = _WORKER_EVALUATORS[key] = Evaluator(beam_factory(), responses_factory(), space)
    return [ev(u) for u in U]


def model_tag(beam_factory: BeamModelFactory, responses_factory: ResponsesFactory,
              space: DesignVectorSpace | None = None) -> str:
    """Name of a (beam model, responses model) pair (and a non-default design space: a
    normalised vector means other designs in another space), for caches and reports."""
    tag = (f"{factory_name(beam_factory)}|{factory_name(responses_factory)}|twistbeam "
           f"{__version__}|code {fingerprint('twistbeam.optimise.models')}")
    if space is not None and not space.is_default:
        tag += f"|space {content_hash(space.describe())}"
    return tag


def factory_name(f: object) -> str:
    """A stable name of a factory: module.qualname, and for a `functools.partial` the name of
    its function plus a content hash of its arguments (never a repr with a memory address,
    which would change every run and defeat the cache)."""
    def digest(obj: object) -> str:
        try:
            return content_hash(obj, length=12)
        except TypeError:  # not JSON-able: its repr without memory addresses
            return content_hash(re.sub(r" at 0x[0-9a-fA-F]+", "", repr(obj)), length=12)

    if isinstance(f, functools.partial):
        args = digest({"args": list(f.args), "kw": f.keywords})
        return f"{factory_name(f.func)}({args})"
    module = getattr(f, "__module__", None)
    qualname = getattr(f, "__qualname__", None)
    if module is None or qualname is None:  # an instance: its class and its content
        cls = type(f)
        return f"{cls.__module__}.{cls.__qualname__}({digest(getattr(f, '__dict__', {}))})"
    return f"{module}.{qualname}"


def _key(u: Sequence[float]) -> tuple[float, ...]:
    return tuple(round(float(v), 12) for v in u)


BASELINE_KEY = (0.0, 0.0, 0.0, 0.0)


def _difference(a: RawEvaluation, b: RawEvaluation) -> str | None:
    """The first difference between two raw evaluations ('name old vs new'), None if they
    are the same to the bit (NaN equal to NaN). Bits, not a tolerance: every execution mode
    pins its BLAS threads (`twistbeam.executor.pinned_blas`), so an evaluation gives
    identical bytes wherever it ran, and any difference means other models or settings."""
    if a.ok != b.ok:
        return f"error {a.error!r} vs {b.error!r}"
    if set(a.responses) != set(b.responses):
        return f"responses {sorted(set(a.responses) ^ set(b.responses))} in one only"
    for name, x, y in [("mass_kg", a.mass_kg, b.mass_kg)] + [
            (k, a.responses[k], b.responses[k]) for k in sorted(a.responses)]:
        if not (x == y or (math.isnan(x) and math.isnan(y))):
            return f"{name} {x!r} vs {y!r}"
    return None


def read_journal(path: Path, tag: str) -> dict[tuple[float, ...], RawEvaluation]:
    """The raw evaluations of model `tag` in the JSONL journal `path` (one record per line,
    `append_journal`), by design key; a last line cut by an interrupt is dropped from the
    file. Records of other models (other tags) are skipped, so one journal can hold the
    evaluations of several models (the optimisation's and the verification's)."""
    if not path.exists():
        return {}
    text = path.read_text()
    if text and not text.endswith("\n"):  # a record cut by an interrupt: drop it
        text = text[: text.rfind("\n") + 1]
        path.write_text(text)
    out: dict[tuple[float, ...], RawEvaluation] = {}
    for line in text.splitlines():
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut by an interrupt
        if rec.get("tag") != tag:
            continue
        ev = RawEvaluation(rec["u"], rec["mass_kg"], rec["responses"], rec["error"])
        out[_key(ev.u)] = ev
    return out


#: the journal is appended and fsynced every JOURNAL_BATCH designs or JOURNAL_SECONDS, so a
#: SIGKILL (or a power cut) loses at most the designs in flight plus one batch
JOURNAL_BATCH = 16
JOURNAL_SECONDS = 2.0


def append_journal(path: Path, tag: str, evs: Sequence[RawEvaluation]) -> None:
    """Append raw evaluations of model `tag` to the JSONL journal `path` (one line each), in
    one write, flushed and fsynced: on disk when this returns."""
    if not evs:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    # vars(): the fields in order, the same JSON as `asdict` without its deep copy of every
    # response (~1 ms per design in `twistbeam evaluate`)
    text = "".join(json.dumps({"tag": tag, **vars(ev)}) + "\n" for ev in evs)
    with path.open("a") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


class EvaluationPool:
    """Raw evaluations over `processes` worker processes, with a cache (and JSONL file).

    processes = 1 evaluates in this process. cluster: evaluate on Dask instead
    ('tcp://host:port' or 'local:N', `twistbeam.executor`); the order of the results, and so
    a seeded NSGA-II run, does not depend on where they ran. Use as a context manager.
    space: the design-vector space of the rows (default: the four section variables).
    """

    def __init__(self, beam_factory: BeamModelFactory, responses_factory: ResponsesFactory,
                 processes: int = 2, cache_file: Path | None = None,
                 cluster: str | None = None, space: DesignVectorSpace | None = None) -> None:
        if processes < 1:
            raise DesignError(f"processes = {processes}: rule 'processes >= 1'")
        self._factories = (beam_factory, responses_factory)
        self.space = space or default_space()
        self.baseline_key = _key(self.space.baseline_u())
        self.tag = model_tag(beam_factory, responses_factory, self.space)
        self.processes = processes
        self.cache: dict[tuple[float, ...], RawEvaluation] = {}
        self.cache_file = cache_file
        self.n_computed = 0
        self.n_cached = 0
        self.cache_discarded = False
        #: why the journal was set aside (None: it was not), for the command to say
        self.discard_reason: str | None = None
        self._loaded_keys: set[tuple[float, ...]] = set()
        self._local: Evaluator | None = None
        self._pool: Executor | None = None
        if processes == 1 and cluster is None:
            # built with BLAS pinned too: a model may compute at load (the surrogate's
            # weights), and the workers build theirs pinned
            with pinned_blas():
                self._local = Evaluator(beam_factory(), responses_factory(), self.space)
        else:
            # fork where available: the workers inherit the imported modules (faster start)
            self._pool = open_executor(
                cluster, processes, fresh_process=False, start_method="fork",
                log_file=cache_file.with_name("dask.log") if cache_file is not None else None)
        # The baseline is always computed afresh: it fails now, not in the middle of a
        # generation, if a model cannot be built, and it fingerprints the models: a cache
        # whose baseline differs (a re-fitted surrogate, changed K&C settings) is discarded.
        base = self._compute([self.baseline_key], journal=False)[0]
        self.n_computed += 1
        if cache_file is not None and cache_file.exists():
            self._load_cache(cache_file)
            old = self.cache.get(self.baseline_key)
            diff = _difference(old, base) if old is not None else None
            if diff is not None:
                # kept beside, not deleted: the user can see what it held
                aside = cache_file.with_name(cache_file.name + ".discarded")
                cache_file.replace(aside)
                self.cache.clear()
                self._loaded_keys.clear()
                self.cache_discarded = True
                self.discard_reason = (
                    f"the journal {cache_file} was not reused (moved to {aside.name}): its "
                    f"baseline differs from this run's ({diff}), so it was computed by other "
                    "models or settings")
        self.cache[self.baseline_key] = base
        if cache_file is not None and self.baseline_key not in self._loaded_keys:
            self._append([base])

    def _compute(self, todo: list[tuple[float, ...]], progress=None, journal: bool = True
                 ) -> list[RawEvaluation]:
        """Evaluate `todo` in order. Each finished evaluation goes into `self.cache` at once,
        so that an interrupt keeps it (`partial_results`), and into the journal in batches
        (`journal`); `progress.advance` per design."""
        if self._pool is None:
            assert self._local is not None  # one of the two is always set
            local = self._local
            # BLAS pinned as in every worker: the same bytes in every mode
            return self._collect(((u, pinned_call(local, list(u))) for u in todo), todo,
                                 progress, journal)
        pool = self._pool
        # chunks of about a quarter of the work per worker, locally and on Dask alike: one
        # design per Dask task made the scheduler's round trips cost 20-90 % on top of the
        # local pool (issue 26); a lost scheduler still loses only the chunks in flight
        # (each finished chunk is kept for resume, `_collect`)
        size = max(1, math.ceil(len(todo) / (4 * pool.n_workers)))
        chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
        bf, rf = self._factories
        for i, c in enumerate(chunks):
            pool.submit(str(i), _eval_chunk, (bf, rf, self.space, [list(u) for u in c]))

        def arrived():
            for o in pool.as_completed():
                if o.error is not None:
                    raise o.error
                if o.lost:
                    raise ClusterError(f"chunk {o.key} of the evaluations: the process running "
                                       "it died (a crash in native code or out of memory)")
                yield from zip(chunks[int(o.key)], o.value, strict=True)

        return self._collect(arrived(), todo, progress, journal)

    def _collect(self, arrived, todo: list[tuple[float, ...]], progress, journal: bool = True
                 ) -> list[RawEvaluation]:
        """Put each evaluation into `self.cache` as it arrives, so that an interrupt keeps it,
        and (`journal`) append it to the cache file in batches of `JOURNAL_BATCH` designs or
        `JOURNAL_SECONDS`, fsynced: a SIGKILL loses at most the designs in flight and one
        batch; a catchable interrupt writes the rest of the batch."""
        out: list[RawEvaluation] = []
        pending: list[RawEvaluation] = []
        flushed = time.monotonic()
        try:
            for u, ev in arrived:
                if stop_requested():  # Exudyn may have swallowed the Ctrl-C
                    raise KeyboardInterrupt
                self.cache[u] = ev
                out.append(ev)
                pending.append(ev)
                if journal and (len(pending) >= JOURNAL_BATCH
                                or time.monotonic() - flushed > JOURNAL_SECONDS):
                    self._append(pending)
                    pending, flushed = [], time.monotonic()
                if progress is not None:
                    progress.advance(failed=not ev.ok)
        except BaseException:
            if self._pool is not None:  # stop the workers now
                self._pool.cancel()
            if self.cache_file is not None and pending:
                self._append(pending)  # kept for resume
            self.n_computed += len(out)
            raise
        if journal:
            self._append(pending)
        return [self.cache[u] for u in todo]

    def _load_cache(self, path: Path) -> None:
        for k, ev in read_journal(path, self.tag).items():
            self.cache[k] = ev
            self._loaded_keys.add(k)

    def map(self, U: np.ndarray | Sequence[Sequence[float]], progress=None
            ) -> list[RawEvaluation]:
        """Raw evaluations of the rows of U (normalised designs), in order. `progress`: a
        `twistbeam.progress.Progress` advanced per computed design."""
        rows = [[float(v) for v in u] for u in U]
        todo = [u for u in dict.fromkeys(_key(u) for u in rows) if u not in self.cache]
        if progress is not None and len(rows) > len(todo):
            progress.advance(len(rows) - len(todo))  # already known
        if todo:
            new = self._compute(todo, progress)  # journalled as they arrive
            self.n_computed += len(new)
        self.n_cached += len(rows) - len(todo)
        return [self.cache[_key(u)] for u in rows]

    def lookup(self, u: Sequence[float]) -> RawEvaluation | None:
        """The evaluation of design u if it has been computed (e.g. before an interrupt)."""
        return self.cache.get(_key(u))

    def _append(self, evs: list[RawEvaluation]) -> None:
        if self.cache_file is not None and evs:
            append_journal(self.cache_file, self.tag, evs)

    def close(self) -> None:
        if self._pool is not None:
            self._pool.cancel()
            self._pool.close()
            self._pool = None

    def __enter__(self) -> EvaluationPool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def score(raw: RawEvaluation, case: ResolvedCase, space: DesignVectorSpace | None = None
          ) -> Evaluation:
    """Objectives of a raw evaluation: f1 = mass [kg], f2 = weighted deviation [-]."""
    space = space or default_space()
    vals = space.values(raw.u)
    base = space.section_space.baseline().as_mm()
    dmm = {k: vals.get(k, base[k]) for k in ("L_upper", "L_lower", "T", "R")}
    layout = {k: vals[k] for k in space.layout_names}
    if not raw.ok:
        return Evaluation(raw.u, dmm, raw.mass_kg, raw.responses, PENALTY, PENALTY,
                          [], False, raw.error, [1.0] * len(case.constraints),
                          [math.nan] * len(case.constraints), layout)
    terms = case.terms(raw.responses)
    return Evaluation(raw.u, dmm, raw.mass_kg, raw.responses, raw.mass_kg, float(sum(terms)),
                      terms, True, None, case.constraint_g(raw.responses),
                      case.margins(raw.responses), layout)


class TwistBeamProblem(Problem):
    """pymoo problem over the population at once (the pool maps over it).

    n_var = the pool's free variables (normalised, [-1, 1]), n_obj = 2 (mass [kg], deviation
    [-]); inequality constraints (pymoo's G, <= 0 satisfied): g = 0 for a valid evaluation, 1
    for an infeasible or failed one, then one per case constraint (its relative violation,
    `twistbeam.optimise.constraints`).
    """

    def __init__(self, case: ResolvedCase, pool: EvaluationPool) -> None:
        super().__init__(n_var=pool.space.n, n_obj=2, n_ieq_constr=1 + len(case.constraints),
                         xl=-1.0, xu=1.0)
        self.case = case
        self.pool = pool
        self.space = pool.space
        self.n_failed = 0

    def _evaluate(self, X: np.ndarray, out: dict, *args: object, **kwargs: object) -> None:
        evs = [score(r, self.case, self.space) for r in self.pool.map(X)]
        self.n_failed += sum(not e.feasible for e in evs)
        out["F"] = np.array([[e.f1, e.f2] for e in evs])
        out["G"] = np.array([[0.0 if e.feasible else 1.0, *e.constraint_g] for e in evs])
