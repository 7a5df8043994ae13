"""Connectivity of one layer of CalculiX 20-node bricks (C3D20/C3D20R) on a structured grid
of a wall extruded through its thickness: the open V's (`calculix.brick_mesh`) and every
family's (`calculix_family.family_brick_mesh`) walls share it."""

from __future__ import annotations

import numpy as np


def c3d20_connectivity(index: dict[tuple[int, int, int], int], coords: np.ndarray,
                       n_rows: int, n_across: int, wrap: int | None = None) -> np.ndarray:
    """C3D20 connectivity (E, 20), 0-based, of one brick layer on the grid `index`.

    index maps (r, j, l) to a node: r = 0 .. 2 n_rows along (odd = mid rows), j across
    (odd = mid nodes), l = 0, 1, 2 through the thickness; n_rows x n_across elements.
    wrap: the number of across grid points of a closed ring (its last element's far side is
    j = 0), None for an open wall. The faces are swapped where the corner frame
    (1-2) x (1-4) . (1-5) of the first element is negative, so that every brick has a
    positive Jacobian (CalculiX's node order, ccx manual section 6.2.8)."""
    elems_l: list[list[int]] = []
    for er in range(n_rows):
        r0, r1, rm = 2 * er, 2 * er + 2, 2 * er + 1
        for ej in range(n_across):
            j0, jm, j1 = 2 * ej, 2 * ej + 1, 2 * ej + 2
            if wrap is not None:
                j1 %= wrap
            # local xi = across, eta = along, zeta = thickness
            c = [(r0, j0), (r0, j1), (r1, j1), (r1, j0)]
            e = [index[(r, j, 0)] for r, j in c] + [index[(r, j, 2)] for r, j in c]
            mid = [(r0, jm), (rm, j1), (r1, jm), (rm, j0)]
            e += [index[(r, j, 0)] for r, j in mid] + [index[(r, j, 2)] for r, j in mid]
            e += [index[(r, j, 1)] for r, j in c]
            elems_l.append(e)
    el = np.array(elems_l)
    a = coords[el[0, 1]] - coords[el[0, 0]]
    b = coords[el[0, 3]] - coords[el[0, 0]]
    if np.dot(np.cross(a, b), coords[el[0, 4]] - coords[el[0, 0]]) < 0:  # faces swapped
        el = el[:, [4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11, 16, 17, 18, 19]]
    return el
