"""Closed-form limits of the K&C tests, shared by the test files that check them on different
vehicles and layouts (docs/suspension.md: rigid-beam limits)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq


def assert_rigid_axle_parallel_stroke(result, template) -> None:
    """Parallel stroke of a rigid beam on stiff bushings: the axle turns as one body about
    the bushing line (parallel to y), so each wheel centre moves on a circle about the left
    pivot, with no toe and no camber. `result` is `kc.parallel_stroke(...)`."""
    c = np.array(template.left.pivot.centre)
    rvec = np.array(template.left.wheel_centre) - c
    for k, s in enumerate(result.stroke):
        a = brentq(lambda a, s=s: rvec[2] * (math.cos(a) - 1) - rvec[0] * math.sin(a) - s,
                   -0.5, 0.5)
        dx = rvec[0] * (math.cos(a) - 1) + rvec[2] * math.sin(a)
        for side in ("left", "right"):
            w = result.wheels[side]
            assert w.spindle_x[k] == pytest.approx(dx, abs=2e-6), (side, k)
            assert abs(math.degrees(w.toe[k])) < 1e-4, (side, k)
            assert abs(math.degrees(w.camber[k])) < 1e-4, (side, k)
    assert abs(result.wheels["left"].spindle_x[0]) > 1e-3  # a real move, > 1 mm at 40 mm
