"""The five virtual tests of one V design in several materials (the material scaling's FE check).

    PYTHONPATH=. python benchmarks/material_fe.py [--out results/material_fe]
        [--design 85,85,5.5,20] [--materials S355,S420MC,6082-T6]

For each material: the project's five nonlinear shell virtual tests (OpenSees; the V
campaign's identification settings, `IdentifySettings(stress_points=None)` on the default
mesh) of the design with that material's E, nu and density, then the identified LumpedBeam,
written to OUT/<material>/beam.json. Each test's result is saved as soon as it is solved
(OUT/<material>/fe/<test>.*), so an interrupted run resumes where it stopped. The FE cache is
not used: its key has no material. ~45 s of a quiet core per material.

`benchmarks/material_scaling_check.py` then compares the identified beams with the S355 beam
scaled by `twistbeam.surrogate.material_scale` (docs/materials.md).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from twistbeam.fe.results import TEST_NAMES, VirtualTestResult
from twistbeam.fe.virtual_tests import run_section_test
from twistbeam.io import atomic_write_text
from twistbeam.lumped.identify import build_family_lumped_beam, fe_settings_for
from twistbeam.lumped.settings import IdentifySettings
from twistbeam.sections import make_section


def _stored(path: Path) -> VirtualTestResult | None:
    if not path.with_suffix(".json").exists():
        return None
    try:
        return VirtualTestResult.from_file(path)
    except (OSError, ValueError, KeyError, TypeError):
        return None  # torn by an interruption: solved again


def solve(material: str, mm: list[float], out: Path, equal_deformation: bool = False
          ) -> dict:
    """The five tests (resumed) and the identified beam of the V `mm` in `material`.
    equal_deformation: the bending tests' force and moment x E / E(S355), so that they
    deform the beam as the S355 tests do (the twist test is displacement-controlled: the
    same twist in every material); written to OUT/<material>@equal-deformation."""
    params = dict(zip(("L_upper_mm", "L_lower_mm", "T_mm", "R_mm"), mm, strict=True))
    section = make_section("open_v", params, material)
    s = IdentifySettings(stress_points=None)
    fe = fe_settings_for(s)
    d = out / material
    if equal_deformation:
        f = section.material.E / make_section("open_v", params).material.E
        fe = fe.model_copy(update={"bend_force": fe.bend_force * f,
                                   "bend_moment": fe.bend_moment * f})
        s = s.model_copy(update={"fe": fe})
        d = out / f"{material}@equal-deformation"
    results, cpu = {}, {}
    for test in TEST_NAMES:
        r = _stored(d / "fe" / test)
        if r is None:
            t0 = time.process_time()
            r = run_section_test(section, test, fe)
            r.save(d / "fe" / test)
            cpu[test] = round(time.process_time() - t0, 1)
            print(f"{material}: {test} solved, {cpu[test]} s CPU", flush=True)
        results[test] = r
    beam = build_family_lumped_beam(section, results, s)
    atomic_write_text(d / "beam.json", beam.model_dump_json(indent=2) + "\n")
    m = section.material
    return {"material": material, "dir": d.name, "bend_force_N": fe.bend_force,
            "bend_moment_Nm": fe.bend_moment, "E": m.E, "nu": m.nu, "rho": m.rho, "cpu_s_now": cpu,
            "wall_time_s": {k: round(float(v.wall_time), 1) for k, v in results.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/material_fe")
    ap.add_argument("--design", default="85,85,5.5,20", help="L_upper,L_lower,T,R [mm]")
    ap.add_argument("--materials", default="S355,S420MC,6082-T6")
    ap.add_argument("--equal-deformation", default="6082-T6",
                    help="materials also run with the bending loads x E / E(S355)")
    a = ap.parse_args()
    out = Path(a.out)
    mm = [float(x) for x in a.design.split(",")]
    runs = [solve(m, mm, out) for m in a.materials.split(",")]
    runs += [solve(m, mm, out, equal_deformation=True)
             for m in a.equal_deformation.split(",") if m]
    atomic_write_text(out / "runs.json", json.dumps({"design_mm": mm, "runs": runs},
                                                    indent=2) + "\n")


if __name__ == "__main__":
    main()
