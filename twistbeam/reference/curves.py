"""K&C response curves common to the three models, and the toe/camber definitions.

One `StrokeCurves` per stroke test (opposite or parallel) and one `LateralCurves` per lateral
force test, whatever model produced them, so the study compares like with like. Columns of the
(P, 2) arrays are (left, right). SI inside: stroke [m], angles [rad], x [m], forces [N].

Definitions (DESIGN.md section 2): toe positive = toe-in, camber positive = top of the wheel
leaning outward, both from the wheel's spin axis relative to the design position (where the
spin axis is +-y). Spindle x = wheel-centre x displacement, positive forward. Fz = vertical
force the stroke driver applies to the wheel centre, positive up.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def toe_camber(spin_axis: np.ndarray, sign: int) -> tuple[float, float]:
    """Toe and camber [rad] of a wheel from its spin axis (any length, vehicle axes).

    sign: +1 left wheel (design spin axis +y), -1 right wheel (design axis -y). With the
    outward axis a = sign * axis... taken as pointing away from the vehicle centre:
    toe-in = atan2(a_x, |a_y| side), camber = -asin(a_z) (outer end of the axis down = top out).
    """
    a = np.asarray(spin_axis, dtype=float)
    a = a / np.linalg.norm(a)
    if a[1] * sign < 0:     # make it the outward axis
        a = -a
    toe = float(np.arctan2(a[0], sign * a[1]))
    camber = float(-np.arcsin(np.clip(a[2], -1.0, 1.0)))
    return toe, camber


@dataclass
class StrokeCurves:
    """Responses of one stroke test. s: left-wheel stroke [m] (right = -s opposite, +s parallel)."""

    test: str                      # 'opposite' | 'parallel'
    model: str                     # 'full_fe' | 'beam_fe' | 'flexible' | 'lumped'
    s: np.ndarray                  # (P,)
    toe: np.ndarray                # (P, 2) [rad]
    camber: np.ndarray             # (P, 2) [rad]
    spindle_x: np.ndarray          # (P, 2) [m]
    fz: np.ndarray                 # (P, 2) [N]
    track: float                   # [m]
    wall_time: float = float("nan")  # [s] for the whole sweep, build included
    info: dict = field(default_factory=dict)

    @property
    def roll_angle(self) -> np.ndarray:
        """atan(2 s / track) [rad] (opposite stroke)."""
        return np.arctan(2.0 * self.s / self.track)

    @property
    def roll_moment(self) -> np.ndarray:
        """(F_left - F_right) / 2 * track [N m]."""
        return 0.5 * (self.fz[:, 0] - self.fz[:, 1]) * self.track

    def roll_stiffness(self, s_ref: float = 0.040) -> float:
        """Secant roll stiffness at s = s_ref [N m/rad] (DESIGN.md section 6)."""
        i = int(np.argmin(np.abs(self.s - s_ref)))
        return float(self.roll_moment[i] / self.roll_angle[i])

    def to_dict(self) -> dict:
        return {"test": self.test, "model": self.model, "s_m": self.s.tolist(),
                "toe_rad": self.toe.tolist(), "camber_rad": self.camber.tolist(),
                "spindle_x_m": self.spindle_x.tolist(), "fz_N": self.fz.tolist(),
                "track_m": self.track, "wall_time_s": self.wall_time, "info": self.info}


@dataclass
class LateralCurves:
    """Lateral force compliance: toe and camber per newton of lateral force [rad/N], (2,) arrays.

    case 'same': both wheels pushed +y (cornering-like); 'opposite': left +y, right -y.
    """

    case: str
    model: str
    force: float                   # [N] magnitude per wheel
    toe_per_N: np.ndarray          # (2,) [rad/N]
    camber_per_N: np.ndarray       # (2,) [rad/N]
    wall_time: float = float("nan")

    def to_dict(self) -> dict:
        return {"case": self.case, "model": self.model, "force_N": self.force,
                "toe_rad_per_N": self.toe_per_N.tolist(),
                "camber_rad_per_N": self.camber_per_N.tolist(), "wall_time_s": self.wall_time}
