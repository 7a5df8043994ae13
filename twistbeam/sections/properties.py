"""Section properties of any family's wall, from sectionproperties (one routine for all).

The wall outline(s) (`MidPath.wall_outlines`) go to sectionproperties' finite-element section
analysis (geometric + warping): A, centroid, second moments, St Venant J (of the real
thick-walled shape: for a closed wall the Bredt-Batho shear flow and the wall's own open
part together), the shear centre and the warping constant. The polar moments about the shear
centre for the Wagner term come from the wall quadrature. Units SI (m, m^2, m^4, m^6).
"""

from __future__ import annotations

import numpy as np

from twistbeam.section import SectionProperties, outline_properties
from twistbeam.sections.geometry import MidPath, dedupe


def path_properties(path: MidPath, T: float, density: float,
                    mesh_size: float = 0.5) -> SectionProperties:
    """Properties of the wall of thickness T [m] about `path`; density [kg/m^3] gives the
    mass per length. mesh_size: largest triangle area of the sectionproperties mesh as a
    fraction of T^2 (the open V's value)."""
    shell, holes = path.wall_outlines(T)
    pts, wts = path.wall_quadrature(T)

    def polar(about: tuple[float, float]) -> tuple[float, float]:
        r2 = np.sum((pts - np.asarray(about)) ** 2, axis=1)
        return float(np.sum(wts * r2)), float(np.sum(wts * r2 * r2))

    return outline_properties(dedupe(shell), [dedupe(h) for h in holes], T, density,
                              mesh_size, polar)


def bredt_batho_J(path: MidPath, T: float) -> float:
    """Bredt-Batho torsion constant of a closed thin wall of constant thickness T [m]:
    J = 4 A_m^2 / (closed integral ds / t) = 4 A_m^2 T / P, with A_m the area the midline
    encloses and P its length [m^4] (Young & Budynas, Roark's Formulas for Stress and Strain,
    8th ed., Table 10.7, thin-walled closed sections; Megson, Aircraft Structures for
    Engineering Students, torsion of closed section beams). Leaves out the wall's own open
    part P T^3 / 3 (`open_wall_J`)."""
    A = path.enclosed_area()
    return 4.0 * A**2 * T / path.length


def open_wall_J(path: MidPath, T: float) -> float:
    """Open thin-walled torsion constant sum(b t^3) / 3 = P T^3 / 3 [m^4] (the limit case of an
    open section; for a closed one, the wall's own part beside the Bredt-Batho shear flow)."""
    return path.length * T**3 / 3.0
