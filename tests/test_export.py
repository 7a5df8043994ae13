"""ADAMS dataset export: statements and numbers (no ADAMS solver available to run it)."""

from __future__ import annotations

import re

import numpy as np
from beam_theory import beam_theory_beam

from twistbeam.export.adams import lumped_beam_adm
from twistbeam.lumped.beam import TwistSpring


def _statements(text: str) -> list[str]:
    """Join continuation lines (starting with ',') into statements; drop comments."""
    out: list[str] = []
    for line in text.splitlines()[1:]:
        if line.startswith("!") or not line.strip():
            continue
        if line.startswith(","):
            out[-1] += " " + line
        else:
            out.append(line)
    return out


def _numbers(s: str, key: str) -> np.ndarray:
    m = re.search(rf"{key} = ([-0-9.eE+, ]+?)(?:,\s*[A-Z]|$)", s)
    return np.array([float(v) for v in m.group(1).split(",")])


def test_adm_statements_and_values():
    k = 1.4e4
    twist = TwistSpring(kind="eq1", k=k, a=1.3 * k * 0.01 ** -0.6, b=1.6, c1=0.004, c2=0.01)
    beam = beam_theory_beam(n=6, twist=twist)
    st = _statements(lumped_beam_adm(beam, origin=(0.15, 0.0, 0.0)))
    kinds = [s.split(",")[0].split("/")[0] for s in st]
    assert kinds.count("PART") == beam.n + 1
    assert kinds.count("JOINT") == kinds.count("SFORCE") == kinds.count("SPLINE") == beam.n - 1
    assert kinds.count("BUSHING") == beam.n - 1
    assert st[-1] == "END"
    part = next(s for s in st if s.startswith("PART/100"))
    mass = float(re.search(r"MASS = ([0-9.eE+-]+)", part).group(1))
    assert abs(mass - beam.links[0].mass) < 1e-8 * mass
    np.testing.assert_allclose(_numbers(part, "IP")[:3], np.array(beam.links[0].inertia[:3]) * 1e6)
    bush = next(s for s in st if s.startswith("BUSHING/1"))
    np.testing.assert_allclose(_numbers(bush, "KT"),
                               [beam.hinges[0].kx * 1e3, 0, beam.hinges[0].kz * 1e3])
    spl = next(s for s in st if s.startswith("SPLINE/1"))
    x, y = _numbers(spl, "X"), _numbers(spl, "Y")
    assert x[0] < 0 < x[-1] and np.all(np.diff(x) > 0)
    np.testing.assert_allclose(y, twist.moment(x) * 1e3, rtol=1e-8)
    marker = next(s for s in st if s.startswith("MARKER/10001"))
    expect = (np.array(beam.links[0].com) + np.array([0.15, 0, 0])) * 1e3
    np.testing.assert_allclose(_numbers(marker, "QP"), expect, rtol=1e-8)
