"""3-D geometry of the suspension for drawing: trailing arms, the beam (its section swept
along the links), pivot bushings, coil springs and wheels, at design position or in a solved
pose (`engine.PoseState`). Vehicle axes ISO 8855 (x forward, y left, z up); output in mm.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from twistbeam.design import Design
from twistbeam.lumped.beam import LumpedBeam
from twistbeam.section import Section
from twistbeam.suspension.model import SIDES
from twistbeam.suspension.template import SuspensionTemplate
from twistbeam.webapp.engine import PoseState

WHEEL_RADIUS = 0.30  # [m], drawing only
SPRING_LENGTH = 0.25  # [m], drawing only
BUSHING_HALF_LENGTH = 0.04  # [m], drawing only


@dataclass
class Polyline:
    """A named 3-D polyline [mm] of one part group ('arm', 'beam', 'bushing', ...)."""

    group: str
    points: np.ndarray  # (N, 3) [mm]


@dataclass
class SuspensionShape:
    lines: list[Polyline] = field(default_factory=list)
    markers: dict[str, np.ndarray] = field(default_factory=dict)  # group -> (N, 3) [mm]


def exaggerate(deformed: SuspensionShape, reference: SuspensionShape,
               factor: float) -> SuspensionShape:
    """Displacements from `reference` scaled by `factor` (both shapes of one design, built
    by `suspension_shape`, so their lines correspond one to one). Drawing only: the rigid
    motions stop being rigid for factor != 1."""
    if factor == 1.0:
        return deformed
    out = SuspensionShape()
    for d, r in zip(deformed.lines, reference.lines, strict=True):
        out.lines.append(Polyline(d.group, r.points + factor * (d.points - r.points)))
    for k, v in deformed.markers.items():
        out.markers[k] = reference.markers[k] + factor * (v - reference.markers[k])
    return out


def _arm_map(pose: PoseState | None, side: str):
    if pose is None:
        return lambda p: np.asarray(p, float)
    r, R, ref = pose.arm_pos[side], pose.arm_rot[side], pose.arm_ref[side]
    return lambda p: r + (np.asarray(p, float) - ref) @ R.T


def suspension_shape(template: SuspensionTemplate, design: Design, beam: LumpedBeam,
                     pose: PoseState | None = None) -> SuspensionShape:
    """Polylines of every part; in `pose` if given (rigid motion of each body), else at design
    position. The beam is drawn as its section midline at every link's mass centre, moved
    with that link, joined along the free edges and the apex: the twist of the links shows."""
    out = SuspensionShape()
    origin = np.asarray(template.beam_origin, float)
    mid = Section(design).midline(2, 4, 2).points  # (9, 2): (x, z) from lower edge to upper
    stations = []
    for i, lk in enumerate(beam.links):
        q = origin + np.column_stack([mid[:, 0], np.full(len(mid), lk.com[1]), mid[:, 1]])
        if pose is not None:
            q = pose.link_pos[i] + (q - pose.link_ref[i]) @ pose.link_rot[i].T
        stations.append(q)
        out.lines.append(Polyline("beam", q * 1e3))
    S = np.array(stations)  # (n, 9, 3)
    for j in (0, len(mid) // 2, len(mid) - 1):  # lower free edge, apex, upper free edge
        out.lines.append(Polyline("beam", S[:, j, :] * 1e3))
    bush, spring_pts, wheel_centres = [], [], []
    for side in SIDES:
        sd = template.sides[side]
        f = _arm_map(pose, side)
        k = beam.n - 1 if side == "left" else 0  # the end link welded to this arm
        weld = pose.link_pos[k] if pose is not None else origin + np.asarray(beam.links[k].com)
        arm = np.array([f(sd.pivot.centre), weld, f(sd.spindle_mount), f(sd.wheel_centre)])
        out.lines.append(Polyline("arm", arm * 1e3))
        axis = np.asarray(sd.pivot.frame[0], float) * BUSHING_HALF_LENGTH
        c = np.asarray(sd.pivot.centre, float)
        out.lines.append(Polyline("bushing", np.array([f(c - axis), f(c + axis)]) * 1e3))
        bush.append(f(c))
        seat = np.asarray(sd.spring.seat, float)
        top = seat + SPRING_LENGTH * np.asarray(sd.spring.direction, float)  # body side, fixed
        out.lines.append(Polyline("spring", np.array([f(seat), top]) * 1e3))
        spring_pts.append(top)
        a = np.asarray(sd.spin_axis, float)
        e1 = np.cross(a, [0.0, 0.0, 1.0])
        if np.linalg.norm(e1) < 1e-9:
            e1 = np.cross(a, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        phi = np.linspace(0.0, 2 * np.pi, 49)
        wc = np.asarray(sd.wheel_centre, float)
        ring = [f(wc + WHEEL_RADIUS * (np.cos(p) * e1 + np.sin(p) * e2)) for p in phi]
        out.lines.append(Polyline("wheel", np.array(ring) * 1e3))
        wheel_centres.append(f(wc))
    out.markers["bushing"] = np.array(bush) * 1e3
    out.markers["spring mount"] = np.array(spring_pts) * 1e3
    out.markers["wheel centre"] = np.array(wheel_centres) * 1e3
    return out
