"""Wall time of all five FE virtual tests of the baseline at the default mesh, 2 processes,
cache disabled (a fresh temporary cache folder). Goal: <= 60 s on 2 cores."""

from __future__ import annotations

import tempfile
import time


def run() -> dict:
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.fe import FESettings
    from twistbeam.fe.runner import run_virtual_tests

    d = DESIGN_SPACE.baseline()
    s = FESettings()
    with tempfile.TemporaryDirectory() as cache:
        t0 = time.perf_counter()
        res = run_virtual_tests(d, s, cache_dir=cache, processes=2)
        wall = time.perf_counter() - t0
        t1 = time.perf_counter()
        run_virtual_tests(d, s, cache_dir=cache, processes=2)
        cached = time.perf_counter() - t1
    tw = res["twist"]
    b = res["bend_fz"]
    return {
        "five_tests_wall_time_s": round(wall, 2),
        "goal_s": 60.0,
        "second_call_cached_s": round(cached, 3),
        "per_test_solve_s": {k: round(v.wall_time, 2) for k, v in res.items()},
        "twist_elements": tw.info["n_elements"], "twist_dof": tw.info["n_dof"],
        "bending_elements": b.info["n_elements"], "bending_dof": b.info["n_dof"],
        "twist_steps_per_sign": s.twist_steps, "twist_newton_stats": tw.info["stats"],
        "bend_steps": s.bend_steps,
        "twist_moment_at_20deg_Nm": round(float(tw.load[-1]), 3),
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
