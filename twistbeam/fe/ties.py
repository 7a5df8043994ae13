"""Large-rotation-correct rigid end ties: stiff corotational elastic beam "spokes".

Each node of an end ring is joined to the reference node by an `elasticBeamColumn` with a
'Corotational' geometric transformation (a 'Linear' one for the linear run). A spoke couples
all six DOFs of its ring node to the reference node like a rigid arm, and its corotational
formulation keeps that true for large rotations, which OpenSees' `rigidLink` does not
(docs/conventions.md §7: -6.5 % torque at 20 deg). Spokes lie in the end plane y = const, so the
beam y axis is never parallel to a spoke and serves as every spoke's vecxz.

The spoke section is a 20 mm square of E = tie_stiffness x E_steel: stiff enough that the tie
is rigid to < 1e-4 of the twist moment, not so stiff that Newton loses digits (checked in
tests/test_fe.py and docs/fe.md).
"""

from __future__ import annotations

import numpy as np
import openseespy.opensees as ops

SPOKE_SIDE = 0.02  # [m] side of the square spoke section


def add_spokes(ref_tag: int, ref_xyz: np.ndarray, ring_tags: list[int], ring_xyz: np.ndarray,
               *, first_elem: int, E: float, G: float, linear: bool, transf_tag: int) -> list[int]:
    """Add one spoke per ring node from the reference node; returns the element tags.

    A ring node closer than 1e-6 m to the reference node is tied by equalDOF instead (a
    zero-length beam is undefined).
    """
    a = SPOKE_SIDE
    A = a * a
    Iy = Iz = a**4 / 12.0
    Jx = 0.1406 * a**4  # St Venant constant of a square
    ops.geomTransf("Linear" if linear else "Corotational", transf_tag, 0.0, 1.0, 0.0)
    tags = []
    tag = first_elem
    for nt, xyz in zip(ring_tags, np.asarray(ring_xyz), strict=True):
        if np.linalg.norm(xyz - ref_xyz) < 1e-6:
            ops.equalDOF(ref_tag, nt, 1, 2, 3, 4, 5, 6)
            tags.append(-1)
            continue
        ops.element("elasticBeamColumn", tag, ref_tag, nt, A, E, G, Jx, Iy, Iz, transf_tag)
        tags.append(tag)
        tag += 1
    return tags
