"""A stand-in surrogate WITH a stress model, for the web app's stress rows before the shipped
surrogate has one: 25 Box-Behnken designs, each a closed-form thin-walled LumpedBeam of 6 links
(`tests.test_surrogate.fast_beam`) carrying the stress model identified from the coarse FE of
the baseline beam (6 links, 3-2-3 shells across, as tests/test_stress.py does; about 7 s, FE
cached). The stress model does not change with the design, the hinge loads do: the stresses
follow the suspension's loads on each design's springs. Plumbing for the tests, not physics
to design with."""

from __future__ import annotations

from pathlib import Path


def stress_standin_surrogate(folder: Path, cache_dir: Path) -> Path:
    """Write ``standin.surrogate.json`` under `folder` and return its path."""
    from tests.test_surrogate import fast_beam
    from twistbeam.design import DESIGN_SPACE
    from twistbeam.fe import FESettings, MeshSpec
    from twistbeam.lumped.identify import identify
    from twistbeam.lumped.settings import IdentifySettings
    from twistbeam.surrogate import Surrogate, TrainingSample, box_behnken, designs_from_normalised

    n = 6
    mesh = MeshSpec(n_links=n, across_lower=3, across_arc=2, across_upper=3)
    fe_beam = identify(DESIGN_SPACE.baseline(), IdentifySettings(n=n, fe=FESettings(mesh=mesh)),
                       cache_dir=cache_dir, processes=1)
    assert fe_beam.stress is not None
    designs = designs_from_normalised(box_behnken(), label="Box-Behnken point")
    samples = [TrainingSample(f"bb{i:02d}", d, fast_beam(d, n).model_copy(
        update={"stress": fe_beam.stress})) for i, d in enumerate(designs)]
    sur = Surrogate.fit(samples, meta={"training_source": "stand-in (tests/webapp_standins.py):"
                                       " closed-form beams with the baseline's coarse-FE "
                                       "stress model", "samples": len(samples)})
    assert sur.has_stress
    path = Path(folder) / "standin.surrogate.json"
    sur.save(path)
    return path
