"""Independent cross-check of the twist test with CalculiX (`ccx`), when it is installed.

Model: the same midline mesh extruded +-T/2 along the section normal into one layer of
20-node bricks with reduced integration (C3D20R) through the thickness; each end face tied
by `*RIGID BODY` to a reference node on the shear-centre axis (docs/conventions.md §7: shells
with *RIGID BODY diverge under NLGEOM, S4R is far too stiff in torsion). The low-y end is
fixed, the high-y rotation node turns about y to the target twist in `steps` increments,
other DOFs per end condition. The moment is the reaction on the rotation node.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from twistbeam.errors import SolverError
from twistbeam.fe.c3d20 import c3d20_connectivity
from twistbeam.fe.calculix_family import family_brick_mesh
from twistbeam.mesh import BeamMesh
from twistbeam.sections.base import FamilySection


def ccx_path() -> str | None:
    """Path of the CalculiX binary, or None."""
    return shutil.which("ccx")


@dataclass
class CcxTwistResult:
    """twist: end-to-end twist at each converged increment [rad]; moment: reaction moment
    about y at the high-y rotation node [N m]; n_elements, n_nodes; wall_time [s]."""

    twist: np.ndarray
    moment: np.ndarray
    n_elements: int
    n_nodes: int
    wall_time: float


def _midline_normals(xz: np.ndarray) -> np.ndarray:
    """Unit in-plane normals at the midline nodes (average of adjacent segment normals)."""
    seg = np.diff(xz, axis=0)
    seg /= np.linalg.norm(seg, axis=1)[:, None]
    nseg = np.column_stack([-seg[:, 1], seg[:, 0]])
    n = np.zeros_like(xz)
    n[:-1] += nseg
    n[1:] += nseg
    n /= np.linalg.norm(n, axis=1)[:, None]
    # keep the wall thickness T across a kinked node (mitre), n . nseg = const
    return n


def brick_mesh(mesh: BeamMesh) -> tuple[np.ndarray, np.ndarray, dict[tuple, int]]:
    """(nodes (N, 3), C3D20 connectivity (E, 20) 0-based) of the extruded wall.

    Grid indices (r, j, l): r = 0 .. 2 (rows - 1) along y (odd = mid rows), j = 0 .. 2 (across
    nodes - 1) (odd = mid), l = 0, 1, 2 through the thickness. A 20-node element uses grid
    points with at most one 'mid' index.
    """
    xz = mesh.midline_xz
    nrm = _midline_normals(xz)
    T = mesh.thickness
    ys = mesh.row_y
    y_half = np.concatenate([np.ravel(np.column_stack([ys[:-1], 0.5 * (ys[:-1] + ys[1:])])),
                             ys[-1:]])
    na = len(xz)
    # across positions incl. midpoints (midline point halfway, normal averaged)
    pts_l: list[np.ndarray] = []
    nrms_l: list[np.ndarray] = []
    for j in range(na):
        pts_l.append(xz[j])
        nrms_l.append(nrm[j])
        if j < na - 1:
            pts_l.append(0.5 * (xz[j] + xz[j + 1]))
            m = nrm[j] + nrm[j + 1]
            nrms_l.append(m / np.linalg.norm(m))
    pts = np.array(pts_l)
    nrms = np.array(nrms_l)
    index: dict[tuple, int] = {}
    coords_l: list[tuple[float, float, float]] = []
    for r, y in enumerate(y_half):
        for j in range(len(pts)):
            for lay in range(3):
                mids = (r % 2) + (j % 2) + (lay == 1)
                if mids > 1:
                    continue
                off = (lay - 1) * 0.5 * T
                p = pts[j] + off * nrms[j]
                index[(r, j, lay)] = len(coords_l)
                coords_l.append((p[0], y, p[1]))
    coords = np.array(coords_l)
    elems = c3d20_connectivity(index, coords, len(ys) - 1, na - 1)
    return coords, elems, index


def run_ccx_twist(mesh: BeamMesh, twist: float, end_condition: str = "axially_free",
                  steps: int = 4, workdir: Path | None = None,
                  timeout: float = 900.0) -> CcxTwistResult:
    """Solve the twist test in CalculiX; twist [rad] end-to-end; returns the moment curve."""
    if ccx_path() is None:
        raise SolverError("CalculiX 'ccx' is not on PATH")

    if isinstance(mesh.section, FamilySection):  # any family but the V (closed, varying)

        coords, elems = family_brick_mesh(mesh)
    else:
        coords, elems, _ = brick_mesh(mesh)
    mat = mesh.section.material
    sc = mesh.section.properties.shear_centre
    y0, y1 = mesh.row_y[0], mesh.row_y[-1]
    tol = 1e-9
    end0 = np.flatnonzero(np.abs(coords[:, 1] - y0) < tol) + 1
    end1 = np.flatnonzero(np.abs(coords[:, 1] - y1) < tol) + 1
    n = len(coords)
    refA, rotA, refB, rotB = n + 1, n + 2, n + 3, n + 4
    lines = ["*HEADING", "twistbeam twist test cross-check", "*NODE"]
    lines += node_lines(coords)
    for tag, y in ((refA, y0), (rotA, y0), (refB, y1), (rotB, y1)):
        lines.append(f"{tag}, {sc[0]:.12g}, {y:.12g}, {sc[1]:.12g}")
    lines += element_lines(elems, "C3D20R", "EALL")
    for name, nset in (("END0", end0), ("END1", end1)):
        lines += nset_lines(name, nset)
    lines += ["*MATERIAL, NAME=STEEL", "*ELASTIC", f"{mat.E:.12g}, {mat.nu:.12g}",
              "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL",
              f"*RIGID BODY, NSET=END0, REF NODE={refA}, ROT NODE={rotA}",
              f"*RIGID BODY, NSET=END1, REF NODE={refB}, ROT NODE={rotB}",
              "*BOUNDARY", f"{refA}, 1, 3", f"{rotA}, 1, 3"]
    fixB = {"floating": [], "axially_free": [1, 3], "axially_fixed": [1, 2, 3]}[end_condition]
    rotfixB = {"floating": [], "axially_free": [1, 3], "axially_fixed": [1, 3]}[end_condition]
    lines += [f"{refB}, {d}, {d}" for d in fixB] + [f"{rotB}, {d}, {d}" for d in rotfixB]
    dt = 1.0 / steps
    lines += [f"*STEP, NLGEOM, INC={50 * steps}", "*STATIC",
              f"{dt:.6g}, 1.0, {dt / 64:.6g}, {dt:.6g}",
              "*BOUNDARY", f"{rotB}, 2, 2, {twist:.12g}",
              "*NODE PRINT, NSET=ROTS, TOTALS=NO", "U, RF", "*END STEP"]
    # node set for output
    idx = lines.index("*MATERIAL, NAME=STEEL")
    lines[idx:idx] = ["*NSET, NSET=ROTS", f"{rotA}, {rotB}"]
    t0 = time.perf_counter()
    out = run_deck(lines, "twist", workdir=workdir, timeout=timeout)
    tw, mo = _parse_dat(out["dat"], rotA, rotB)
    return CcxTwistResult(twist=tw, moment=mo, n_elements=len(elems), n_nodes=n,
                          wall_time=time.perf_counter() - t0)


def _parse_dat(dat: str, rotA: int, rotB: int) -> tuple[np.ndarray, np.ndarray]:
    """End-to-end twist and moment per increment from the .dat NODE PRINT blocks."""
    tw_l, mo_l = [0.0], [0.0]
    blocks = dat.split("displacements (vx,vy,vz)")
    for blk in blocks[1:]:
        disp_part, _, rest = blk.partition("forces (fx,fy,fz)")
        u = _rows(disp_part)
        f = _rows(rest.split("displacements")[0])
        if rotB in u and rotA in u and rotB in f:
            tw_l.append(u[rotB][1] - u[rotA][1])
            mo_l.append(-f[rotA][1] if rotA in f else f[rotB][1])
    tw = np.array(tw_l)
    mo = np.array(mo_l)
    if len(tw) < 2 or not math.isfinite(mo[-1]):
        raise SolverError("ccx: no converged increment found in the .dat file")
    return tw, mo


def _rows(text: str) -> dict[int, tuple[float, float, float]]:
    out = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 4:
            try:
                out[int(parts[0])] = (float(parts[1]), float(parts[2]), float(parts[3]))
            except ValueError:
                continue
    return out


# -- deck writing and running, shared by the twist check and the buckling analyses ----------
def node_lines(coords: np.ndarray, first: int = 1) -> list[str]:
    """`*NODE` data lines of (N, 3) coordinates [m], tags first .. first + N - 1."""
    return [f"{i + first}, {x:.12g}, {y:.12g}, {z:.12g}" for i, (x, y, z) in enumerate(coords)]


def element_lines(elems: np.ndarray, etype: str, elset: str) -> list[str]:
    """`*ELEMENT` block of 0-based connectivity (E, k); element tags 1 .. E. ccx reads at most
    16 entries per line, so long rows continue on the next line."""
    lines = [f"*ELEMENT, TYPE={etype}, ELSET={elset}"]
    for k, e in enumerate(elems):
        ids = [str(int(i) + 1) for i in e]
        if len(ids) > 15:
            lines.append(f"{k + 1}, " + ", ".join(ids[:15]) + ",")
            lines.append(", ".join(ids[15:]))
        else:
            lines.append(f"{k + 1}, " + ", ".join(ids))
    return lines


def nset_lines(name: str, tags: np.ndarray | list[int]) -> list[str]:
    """`*NSET` block of 1-based node tags, 12 per line."""
    t = [int(i) for i in tags]
    return [f"*NSET, NSET={name}"] + [", ".join(str(i) for i in t[k:k + 12])
                                      for k in range(0, len(t), 12)]


def run_deck(lines: list[str], job: str, *, workdir: Path | None = None,
             timeout: float = 900.0) -> dict[str, str]:
    """Write `job.inp` from deck lines, run ccx (one thread), return the text of its .dat
    and .frd files and its stdout ({'dat', 'frd', 'stdout'}). A temporary folder is removed
    afterwards; a given `workdir` is kept (for ParaView/cgx inspection)."""
    exe = ccx_path()
    if exe is None:
        raise SolverError("CalculiX 'ccx' is not on PATH")
    own = workdir is None
    wd = Path(tempfile.mkdtemp(prefix="twistbeam-ccx-")) if workdir is None else Path(workdir)
    wd.mkdir(parents=True, exist_ok=True)
    try:
        (wd / f"{job}.inp").write_text("\n".join(lines) + "\n")
        proc = subprocess.run([exe, job], cwd=wd, capture_output=True, text=True,
                              timeout=timeout,
                              env={"OMP_NUM_THREADS": "1", "PATH": "/usr/bin:/bin"})
        dat = (wd / f"{job}.dat").read_text() if (wd / f"{job}.dat").exists() else ""
        frd = (wd / f"{job}.frd").read_text() if (wd / f"{job}.frd").exists() else ""
        if proc.returncode != 0 or ("job finished" not in proc.stdout.lower() and not dat):
            raise SolverError(f"ccx failed (rc {proc.returncode}): {proc.stdout[-800:]}")
    finally:
        if own:
            shutil.rmtree(wd, ignore_errors=True)
    return {"dat": dat, "frd": frd, "stdout": proc.stdout}
