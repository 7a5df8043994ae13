"""Lumped-compliance linkage model of the torsion beam (paper section 3.2).

Public API: `LumpedBeam`, `Link`, `Hinge`, `TwistSpring` (the model, JSON), `IdentifySettings`,
`identify` (runs the FE virtual tests, then identifies), `build_lumped_beam` (pure: results ->
LumpedBeam), `link_mass_properties` (mass, mass centre, inertia per link). See docs/lumped.md.
"""

from twistbeam.lumped.beam import Hinge, Link, LumpedBeam, TwistSpring
from twistbeam.lumped.identify import IdentifySettings, build_lumped_beam, identify
from twistbeam.lumped.mass import link_mass_properties

__all__ = ["Hinge", "IdentifySettings", "Link", "LumpedBeam", "TwistSpring",
           "build_lumped_beam", "identify", "link_mass_properties"]
