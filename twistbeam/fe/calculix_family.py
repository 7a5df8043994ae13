"""CalculiX solid model of any section family's beam (closed rings, sections varying along
the beam): the midline surface of `BeamMesh` extruded +-T/2 along each ring's own normals
into one layer of 20-node bricks, for `twistbeam.fe.calculix.run_ccx_twist`. The open V
keeps `calculix.brick_mesh` (its numbers unchanged)."""

from __future__ import annotations

import numpy as np

from twistbeam.fe.c3d20 import c3d20_connectivity
from twistbeam.mesh import BeamMesh
from twistbeam.sections.base import FamilySection


def _ring_normals(xz: np.ndarray, closed: bool) -> np.ndarray:
    """Unit in-plane normals at the ring's nodes (average of the adjacent segments')."""
    nxt = np.roll(xz, -1, axis=0) - xz if closed else np.diff(xz, axis=0)
    seg = nxt / np.linalg.norm(nxt, axis=1)[:, None]
    nseg = np.column_stack([-seg[:, 1], seg[:, 0]])
    if closed:
        n = nseg + np.roll(nseg, 1, axis=0)
    else:
        n = np.zeros_like(xz)
        n[:-1] += nseg
        n[1:] += nseg
    return n / np.linalg.norm(n, axis=1)[:, None]


def family_brick_mesh(mesh: BeamMesh) -> tuple[np.ndarray, np.ndarray]:
    """(nodes (N, 3) [m], C3D20 connectivity (E, 20), 0-based) of a family's extruded wall.

    Grid (r, j, l): r over rows and mid rows along y, j over ring nodes and mid nodes (a
    closed ring wraps), l = 0, 1, 2 through the thickness; mid rows take the section's own
    midline at their y (`FamilySection.mesh_rows`), so a varying section stays exact there."""
    sec = mesh.section
    assert isinstance(sec, FamilySection)
    closed = mesh.closed
    T = mesh.thickness
    ys = mesh.row_y
    y_half = np.concatenate([np.ravel(np.column_stack([ys[:-1], 0.5 * (ys[:-1] + ys[1:])])),
                             ys[-1:]])
    rings = sec.mesh_rows(y_half, mesh.settings.across)
    na = rings.shape[1]
    nj = 2 * na if closed else 2 * na - 1
    index: dict[tuple[int, int, int], int] = {}
    coords: list[tuple[float, float, float]] = []
    for r, (y, xz) in enumerate(zip(y_half, rings, strict=True)):
        nrm = _ring_normals(xz, closed)
        nxt = np.roll(np.arange(na), -1)
        for j in range(nj):
            if j % 2 == 0:
                p, n = xz[j // 2], nrm[j // 2]
            else:
                a, b = j // 2, nxt[j // 2]
                p = 0.5 * (xz[a] + xz[b])
                n = nrm[a] + nrm[b]
                n = n / np.linalg.norm(n)
            for lay in range(3):
                if (r % 2) + (j % 2) + (lay == 1) > 1:
                    continue
                q = p + (lay - 1) * 0.5 * T * n
                index[(r, j, lay)] = len(coords)
                coords.append((float(q[0]), float(y), float(q[1])))
    xyz = np.array(coords)
    el = c3d20_connectivity(index, xyz, len(ys) - 1, mesh.per_row, nj if closed else None)
    return xyz, el
