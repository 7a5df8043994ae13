"""twistbeam: torsion-beam rear suspension design with a lumped-compliance linkage model.

Pipeline (docs/conventions.md §1): Design -> Section -> BeamMesh -> virtual tests (nonlinear shell
FE) -> identification -> LumpedBeam -> suspension (multibody) -> K&C tests -> surrogate ->
optimiser. Units are SI inside the code.
"""

__version__ = "0.1.0"
