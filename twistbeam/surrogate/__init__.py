"""Surrogate models (paper section 3.4): DOE, the FE training campaign, RBF models, validation.

Public API:
    box_behnken(), latin_hypercube(n, seed), designs_from_normalised(u)
    run_campaign(designs, out_dir, identify_fn=fe_identify, processes=2, settings=None)
    standard_samples(heldout, seed), load_campaign(dir, role)
    Surrogate.fit(samples, settings), .predict(design), .save(path), Surrogate.load(path)
    SurrogateSettings, load_shipped(), leave_one_out(samples, settings)
"""

from twistbeam.surrogate.campaign import (
    CampaignError,
    CampaignSample,
    fe_identify,
    load_campaign,
    run_campaign,
    standard_samples,
    theory_identify,
)
from twistbeam.surrogate.doe import box_behnken, designs_from_normalised, latin_hypercube
from twistbeam.surrogate.model import (
    Surrogate,
    SurrogateError,
    SurrogateSettings,
    TrainingSample,
    leave_one_out,
    load_shipped,
)

__all__ = [
    "CampaignError", "CampaignSample", "Surrogate", "SurrogateError", "SurrogateSettings",
    "TrainingSample", "box_behnken", "designs_from_normalised", "fe_identify", "latin_hypercube",
    "leave_one_out", "load_campaign", "load_shipped", "run_campaign", "standard_samples",
    "theory_identify",
]
