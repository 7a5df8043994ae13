"""The shell beam inside the full-suspension FE, and its linear matrices for the flexible body.

Stand-in until `twistbeam.fe` (issue 3) exposes its model-building functions: the same model as
the virtual tests -- `twistbeam.mesh.BeamMesh` swept midline, ASDShellQ4 (corotational for the
nonlinear FE, plain for the linear matrices) with an elastic membrane-plate section, each end ring
tied to a reference node on the shear-centre axis by very stiff corotational beam spokes (exact
under large rotation; OpenSees rigidLink is not). `build_shell_beam` is written to be replaced by
the fe package's builder with the same arguments and return value.
"""

from __future__ import annotations

import numpy as np

from twistbeam.mesh import BeamMesh


def shell_mesh(model) -> BeamMesh:
    """The whole-beam mesh of a FullSuspensionFE's design and mesh settings."""
    return BeamMesh(model.section, model.settings.mesh)


def build_shell_beam(model, corotational: bool = True) -> tuple[int, int]:
    """Add the shell beam to the current OpenSees model of `model` (a FullSuspensionFE).

    Returns the (low-y, high-y) end reference node tags (vehicle coordinates: the mesh is
    shifted by geometry.beam_origin). Stores the node tags of the mesh in model.shell_nodes.
    """
    import openseespy.opensees as ops

    mesh = shell_mesh(model)
    mat = model.material
    o = np.asarray(model.geometry.beam_origin)
    tags = [model._node(p + o) for p in mesh.nodes]
    sec = model._t("section")
    ops.section("ElasticMembranePlateSection", sec, mat.E, mat.nu, mesh.thickness, mat.rho)
    for q in mesh.quads:
        args = ["-corotational"] if corotational else []
        ops.element("ASDShellQ4", model._t("ele"), *(tags[i] for i in q), sec, *args)
    sc = model.section.properties.shear_centre
    L = mesh.length
    refs = []
    for ring, y in ((mesh.end_first, -0.5 * L), (mesh.end_last, 0.5 * L)):
        r = model._node(o + np.array([sc[0], y, sc[1]]))
        for i in ring:
            model._spoke(r, tags[i])
        refs.append(r)
    model.shell_nodes = tags
    model.shell_mesh = mesh
    return refs[0], refs[1]
