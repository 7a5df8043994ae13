"""`run_virtual_tests`: the public entry point of the FE stage (cached, optionally parallel).

OpenSees holds one global model per process, so parallel tests run in separate processes
(multiprocessing 'spawn' pool, one test per task; each task wipes and rebuilds its model).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from twistbeam.design import Design, Template
from twistbeam.fe import cache
from twistbeam.fe.results import TEST_NAMES, TestName, VirtualTestResult
from twistbeam.fe.settings import FESettings
from twistbeam.fe.virtual_tests import FEConvergenceError, code_version, design_mm, run_test

# How many tests were actually solved by run_virtual_tests in this process (cache misses);
# lets tests and benchmarks prove that a second call solves nothing.
SOLVE_COUNT = {"n": 0}


def _worker(args: tuple) -> tuple[str, VirtualTestResult | None, FEConvergenceError | None]:
    design, test, settings_json, linear, template = args
    settings = FESettings.model_validate_json(settings_json)
    try:
        return test, run_test(design, test, settings, linear, template=template), None
    except FEConvergenceError as e:
        return test, None, e


def run_virtual_tests(design: Design, settings: FESettings | None = None, *,
                      tests: Iterable[TestName] = TEST_NAMES, cache_dir: Path | None = None,
                      processes: int = 1, linear: bool = False, progress: bool = False,
                      template: Template | None = None) -> dict[str, VirtualTestResult]:
    """Run (or read from the cache) the requested virtual tests of a design.

    settings: FESettings (default FESettings()); tests: subset of TEST_NAMES; cache_dir:
    default $TWISTBEAM_CACHE or ~/.cache/twistbeam; processes: parallel worker processes;
    linear: small-displacement run of the same model; template: the beam geometry (length,
    included angle; default `Template()`, the baseline's 1.2 m beam), part of the cache key.
    Returns {test name: result}.
    Raises FEConvergenceError (after saving the converged part as `<key>-partial.*` in the
    cache folder, path in `.partial_path`) if a test fails; tests that converged are cached.
    """
    settings = settings or FESettings()
    tests = list(tests)
    for t in tests:
        if t not in TEST_NAMES:
            raise ValueError(f"tests: {t!r} is not a virtual test; rule 'one of "
                             f"{', '.join(TEST_NAMES)}'")
    if not isinstance(processes, int) or processes < 1:
        raise ValueError(f"processes = {processes!r}: rule 'integer >= 1'")
    cdir = Path(cache_dir) if cache_dir is not None else cache.default_cache_dir()
    version = code_version()
    dmm = design_mm(design)
    template = template or Template()
    keys: dict[str, str] = {t: cache.cache_key(dmm, settings.key(), t, linear, version,
                                               template.key()) for t in tests}
    out: dict[str, VirtualTestResult] = {}
    todo: list[TestName] = []
    for t in tests:
        hit = cache.lookup(cdir, keys[t])
        if hit is not None:
            out[t] = hit
        else:
            todo.append(t)
    # longest first (the twist test) so the pool finishes evenly
    todo.sort(key=lambda t: t != "twist")
    jobs = [(design, t, settings.model_dump_json(), linear, template) for t in todo]
    failure: FEConvergenceError | None = None

    def handle(test: str, res: VirtualTestResult | None, err: FEConvergenceError | None) -> None:
        nonlocal failure
        SOLVE_COUNT["n"] += 1
        if res is not None:
            cache.store(cdir, keys[test], res)
            out[test] = res
        elif err is not None:
            if err.partial is not None:
                err.partial_path = cache.store(cdir, keys[test], err.partial, partial=True)
            failure = failure or err

    if jobs:
        results: Iterable[tuple[str, VirtualTestResult | None, FEConvergenceError | None]]
        pool: Any = None  # multiprocessing.pool.Pool when parallel
        if processes == 1 or len(jobs) == 1:
            results = map(_worker, jobs)
        else:
            pool = mp.get_context("spawn").Pool(min(processes, len(jobs)))
            results = pool.imap_unordered(_worker, jobs)
        try:
            if progress:
                from rich.progress import Progress

                with Progress() as bar:
                    task = bar.add_task(f"FE virtual tests{' (linear)' if linear else ''}",
                                        total=len(jobs))
                    for r in results:
                        handle(*r)
                        bar.advance(task)
            else:
                for r in results:
                    handle(*r)
        finally:
            if pool is not None:
                pool.close()
                pool.join()
    if failure is not None:
        raise failure
    return {t: out[t] for t in tests}
