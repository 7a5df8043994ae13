"""The downloadable files of the current design, produced by the library's writers:
design file (TOML, mm), LumpedBeam JSON, ADAMS .adm dataset, K&C curves CSV."""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

from twistbeam.design import save_design
from twistbeam.export.adams import to_adm
from twistbeam.suspension.template import SuspensionTemplate
from twistbeam.webapp.engine import DesignResult

EXPORT_KINDS = ("design", "beam", "adm", "kc")


@dataclass(frozen=True)
class ExportFile:
    filename: str
    content: str
    mime: str


def design_file(result: DesignResult, name: str = "design") -> ExportFile:
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / f"{name}.toml"
        save_design(result.design, p, units="mm", name=name)
        return ExportFile(p.name, p.read_text(), "application/toml")


def beam_file(result: DesignResult, name: str = "design") -> ExportFile:
    return ExportFile(f"{name}_beam.json", result.beam.model_dump_json(indent=2) + "\n",
                      "application/json")


def adm_file(result: DesignResult, template: SuspensionTemplate,
             name: str = "design") -> ExportFile:
    x, y, z = template.beam_origin
    text = to_adm(result.beam, origin=(x, y, z),
                  title=f"twistbeam lumped-compliance torsion beam: {name}")
    return ExportFile(f"{name}.adm", text, "text/plain")


def kc_csv(result: DesignResult, name: str = "design") -> ExportFile:
    """The opposite-stroke curves of both wheels (units in the column names)."""
    tab = result.stroke.table()
    cols = list(tab)
    lines = [",".join(cols)]
    for i in range(len(tab[cols[0]])):
        lines.append(",".join(f"{float(tab[c][i]):.10g}" for c in cols))
    return ExportFile(f"{name}_kc_opposite_stroke.csv", "\n".join(lines) + "\n", "text/csv")


def export(kind: str, result: DesignResult, template: SuspensionTemplate,
           name: str = "design") -> ExportFile:
    """One export by kind ('design', 'beam', 'adm', 'kc')."""
    if kind == "design":
        return design_file(result, name)
    if kind == "beam":
        return beam_file(result, name)
    if kind == "adm":
        return adm_file(result, template, name)
    if kind == "kc":
        return kc_csv(result, name)
    raise ValueError(f"export kind = {kind!r}: rule 'one of {', '.join(EXPORT_KINDS)}'")
