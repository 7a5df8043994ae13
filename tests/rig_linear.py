"""Test support (NOT a library model): closed-form linear statics of a twist-beam axle in its
two limits, independent of Exudyn and of `twistbeam.suspension.rig`.

Two rigid bodies (left and right arm + half beam), small displacements q_b = (u, theta) at
each wheel centre, springs of the template (pivot bushings: K = F^T diag(k) F in vehicle axes,
translational and rotational; coil springs: k d d^T at the seat), joined by
- 'weld' (a rigid beam: the rigid-axle limit), 6 equations, or
- 'revolute' about the beam's hinge line (a beam rigid in bending, free in twist: the
  trailing-arm limit with a free twist), 5 equations,
with the wheel centres' z prescribed (the rig's drivers). The KKT system is solved exactly.
A point p of body b moves by u_b + theta_b x (p - wc_b).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from twistbeam.suspension.template import SuspensionTemplate

SIDES = ("left", "right")


def skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


@dataclass
class LinearAxle:
    template: SuspensionTemplate
    joint: Literal["weld", "revolute"]
    axis_point: np.ndarray  # a point on the revolute axis (vehicle axes) [m]
    contact_drop: float = 0.3

    def _B(self, b: int, p: np.ndarray) -> np.ndarray:
        """3 x 12: displacement of point p of body b."""
        wc = np.asarray(self.template.sides[SIDES[b]].wheel_centre)
        B = np.zeros((3, 12))
        B[:, 6 * b:6 * b + 3] = np.eye(3)
        B[:, 6 * b + 3:6 * b + 6] = -skew(np.asarray(p) - wc)
        return B

    def solve(self, strokes=(0.0, 0.0), contact=None, centre=None, torque=None) -> dict:
        """Per side: toe, camber, pitch [rad] (small angles), wc (3,) [m], cp_y [m],
        force_z [N] (driver force on the wheel, + up). Loads: per side 3-vectors."""
        t = self.template
        K = np.zeros((12, 12))
        f = np.zeros(12)
        for b, name in enumerate(SIDES):
            s = t.sides[name]
            F = np.asarray(s.pivot.frame)
            Kt = F.T @ np.diag(s.pivot.translational) @ F
            Kr = F.T @ np.diag(s.pivot.rotational) @ F
            B = self._B(b, s.pivot.centre)
            K += B.T @ Kt @ B
            K[6 * b + 3:6 * b + 6, 6 * b + 3:6 * b + 6] += Kr
            d = np.asarray(s.spring.direction)
            B = self._B(b, s.spring.seat)
            K += s.spring.rate * B.T @ np.outer(d, d) @ B
            wc = np.asarray(s.wheel_centre)
            if contact is not None:
                f += self._B(b, wc - [0, 0, self.contact_drop]).T @ np.asarray(contact[b])
            if centre is not None:
                f += self._B(b, wc).T @ np.asarray(centre[b])
            if torque is not None:
                f[6 * b + 3:6 * b + 6] += np.asarray(torque[b])
        rows, rhs = [], []
        for b in range(2):
            a = np.zeros(12)
            a[6 * b + 2] = 1.0
            rows.append(a)
            rhs.append(strokes[b])
        J = self._B(0, self.axis_point) - self._B(1, self.axis_point)
        rows += list(J)
        rhs += [0.0, 0.0, 0.0]
        rot = np.zeros((3, 12))
        rot[:, 3:6], rot[:, 9:12] = np.eye(3), -np.eye(3)
        rows += list(rot if self.joint == "weld" else rot[[0, 2]])  # revolute about y
        rhs += [0.0] * (3 if self.joint == "weld" else 2)
        A = np.array(rows)
        n = len(rows)
        M = np.block([[K, A.T], [A, np.zeros((n, n))]])
        x = np.linalg.solve(M, np.concatenate([f, rhs]))
        q, lam = x[:12], x[12:]
        out = {}
        for b, name in enumerate(SIDES):
            u, th = q[6 * b:6 * b + 3], q[6 * b + 3:6 * b + 6]
            sgn = 1.0 if name == "left" else -1.0
            out[name] = {"toe": -sgn * th[2], "camber": -sgn * th[0], "pitch": th[1],
                         "wc": u, "cp_y": u[1] + self.contact_drop * th[0],
                         "force_z": -lam[b]}
        return out
