"""Batch mode: evaluate many designs from a file and write the results to a file.

So that an external optimiser (the paper's iSIGHT) can drive twistbeam through file I/O.
Formats (docs/batch.md):

Input, by suffix:
- ``.json``: one design object, a list of design objects, or ``{"designs": [...]}``. A design
  object is the `twistbeam.design.DesignFile` format: ``units`` ('mm', 'm' or
  'normalised'), ``L_upper``, ``L_lower``, ``T``, ``R``, optional ``name`` and
  ``enforce_bounds``.
- ``.csv``: a header row with ``L_upper,L_lower,T,R`` and optionally ``units`` (per row;
  default 'mm'), ``name`` and ``enforce_bounds``; one design per row.
Either format may also give layout variables (`twistbeam.suspension.layout.LAYOUT_NAMES`;
units in the names): JSON as fields of the design object, CSV as columns (an empty cell keeps
the vehicle's value). They are applied to the vehicle in the multibody model.
Either format may also give a ``family`` and a ``material`` (`twistbeam.batch_families`): a
row of another section family gives that family's parameters as its columns (units in their
names); such a row, or a V of a material other than S355, is checked like any other and
evaluated through its family's beam model scaled to its material where there is one (the
CLI's `evaluate`; otherwise its record has its mass and says why).
Every design is validated before any computation; all problems are reported together, each
naming the row (or list index), the field, the value and the rule.

Output, by suffix (``.json`` or ``.csv``): per design its name, variables (normalised and mm),
beam mass [kg] (f1), the responses (unit in each name), and, for a case study, f2 and its
terms. A design whose evaluation fails gets ``error`` set and the others are still written.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path

from pydantic import ValidationError

from twistbeam.batch_families import (
    FAMILY_COLUMNS,
    PARAMETER_COLUMNS,
    REFUSED_RULE,
    V_FAMILY,
    FamilyDesign,
    as_number,
    check_material,
    split_family,
    validate_family_row,
)
from twistbeam.design import DESIGN_SPACE, VARIABLES, BeamTemplate, Design, DesignError, DesignFile
from twistbeam.errors import InputError, LimitError
from twistbeam.io import (
    atomic_write_json,
    atomic_write_text,
    error_rule,
    loc_text,
    parse_structured,
    read_text_file,
    validation_problems,
)
from twistbeam.io import check_output_path as _check_path
from twistbeam.limits import check_limit
from twistbeam.optimise.variables import all_free_space, default_space
from twistbeam.progress import Progress
from twistbeam.suspension.layout import LAYOUT_NAMES, Layout

CSV_REQUIRED = VARIABLES
CSV_OPTIONAL = ("units", "name", "enforce_bounds", *LAYOUT_NAMES, *FAMILY_COLUMNS,
                *PARAMETER_COLUMNS)
MAX_ERRORS_SHOWN = 20
CSV_BOOLEANS = {"true": True, "false": False, "1": True, "0": False, "yes": True, "no": False}


class BatchInputError(DesignError):
    """The batch input file is invalid; the message lists every problem found."""


@dataclass(frozen=True)
class BatchDesign:
    """One validated design of a batch; `where` says where it came from (for messages)."""

    name: str
    design: Design
    where: str
    layout: Layout = field(default_factory=Layout)  # layout variables the design sets
    tagged: bool = False  # the row named its family / material (its record says them)


def _pydantic_problems(where: str, err: ValidationError, raw: object) -> list[str]:
    out = []
    for e, line in zip(err.errors(include_url=False), validation_problems(err), strict=True):
        loc = loc_text(e["loc"])
        if not loc:
            out.append(f"{where}, design: {line}")
        elif e["type"] == "missing":
            out.append(f"{where}, field {line}")
        else:  # the value as written in the file (a CSV cell is shown as its text)
            value = raw.get(loc) if isinstance(raw, dict) else None
            out.append(f"{where}, field {loc}, value {value!r}: {error_rule(e)}")
    return out


def _validate(where: str, raw: object, default_name: str
              ) -> tuple[BatchDesign | FamilyDesign | None, list[str]]:
    if not isinstance(raw, dict):
        return None, [f"{where}: value {raw!r}: rule 'a design object with units, L_upper, "
                      "L_lower, T, R'"]
    tagged = any(k in raw for k in FAMILY_COLUMNS)
    family, mat, raw = split_family(raw)
    if family != V_FAMILY:
        return validate_family_row(where, family, mat, raw, default_name)
    if mat != "S355":  # a V of another material: a family row (its beam model scaled)
        problem = check_material(mat)
        if problem:
            return None, [f"{where}: {problem}"]
        if raw.get("units", "mm") != "mm":
            return None, [f"{where}: units = {raw.get('units')!r}: rule 'a V of material "
                          f"{mat}: units = mm'"]
        v = {f"{k}_mm": raw[k] for k in VARIABLES if k in raw}
        v.update({k: raw[k] for k in raw if k not in (*VARIABLES, "units")})
        return validate_family_row(where, V_FAMILY, mat, v, default_name)
    lay_raw = {k: raw[k] for k in LAYOUT_NAMES if k in raw and raw[k] is not None}
    sec_raw = {k: v for k, v in raw.items() if k not in LAYOUT_NAMES}
    problems: list[str] = []
    layout = Layout()
    try:
        layout = Layout.model_validate(lay_raw)
    except ValidationError as e:
        problems += _pydantic_problems(where, e, lay_raw)
    try:
        df = DesignFile.model_validate(sec_raw)
    except ValidationError as e:
        return None, problems + _pydantic_problems(where, e, sec_raw)
    except DesignError as e:
        return None, [*problems, f"{where}: {e}"]
    if problems:
        return None, problems
    return BatchDesign(df.name or default_name, df.to_design(), where, layout, tagged), []


def _raise(path: Path, problems: list[str]) -> None:
    shown = problems[:MAX_ERRORS_SHOWN]
    more = len(problems) - len(shown)
    text = f"{path}: {len(problems)} problem(s) in the batch input, nothing was computed:\n  "
    text += "\n  ".join(shown) + (f"\n  ... and {more} more" if more else "")
    raise BatchInputError(text)


def _json_designs(path: Path, text: str) -> list[tuple[str, object]]:
    try:
        doc = parse_structured(text, ".json", str(path))
    except LimitError:
        raise
    except InputError as e:
        raise BatchInputError(str(e)) from None
    if isinstance(doc, dict) and "designs" in doc:
        extra = set(doc) - {"designs"}
        if extra:
            raise BatchInputError(f"{path}: unknown top-level key(s) {sorted(extra)}: rule "
                                  "'only \"designs\"'")
        doc = doc["designs"]
        if not isinstance(doc, list):
            raise BatchInputError(f"{path}: designs = {type(doc).__name__}: rule 'designs "
                                  "is a list of design objects'")
        return [(f"designs[{i}]", d) for i, d in enumerate(doc)]
    if isinstance(doc, list):
        return [(f"item [{i}]", d) for i, d in enumerate(doc)]
    if isinstance(doc, dict):
        return [("design", doc)]
    raise BatchInputError(f"{path}: top level is {type(doc).__name__}: rule 'a design object, "
                          "a list of them, or {\"designs\": [...]}'")


class _CellCount(str):
    """A CSV row's wrong cell count, in words (a JSON design that is a string is not one)."""


def _csv_designs(path: Path, text: str) -> list[tuple[str, object]]:
    try:
        return _csv_rows(path, text)
    except csv.Error as e:  # a cell beyond the csv module's field size limit, a stray quote
        raise BatchInputError(f"{path}: not valid CSV ({e}): rule 'comma-separated cells of "
                              "at most 131072 characters'") from None


def _csv_rows(path: Path, text: str) -> list[tuple[str, object]]:
    reader = csv.reader(io.StringIO(text))
    try:
        header = [h.strip() for h in next(reader)]
    except StopIteration:
        raise BatchInputError(f"{path}: empty CSV: rule 'a header row L_upper,L_lower,T,R"
                              "[,units][,name]'") from None
    # with a family column, each row's own family says which columns it needs
    missing = [] if "family" in header else [c for c in CSV_REQUIRED if c not in header]
    unknown = [c for c in header if c not in CSV_REQUIRED + CSV_OPTIONAL]
    dup = sorted({c for c in header if header.count(c) > 1})
    if missing or unknown or dup:
        parts = []
        if missing:
            parts.append(f"missing column(s) {missing}")
        if unknown:
            parts.append(f"unknown column(s) {unknown}")
        if dup:
            parts.append(f"repeated column(s) {dup}")
        raise BatchInputError(f"{path}: header {header}: {'; '.join(parts)}: rule 'columns "
                              f"{', '.join(CSV_REQUIRED)} and optionally "
                              f"{', '.join(CSV_OPTIONAL)}'")
    out: list[tuple[str, object]] = []
    for lineno, cells in enumerate(reader, start=2):
        if not any(c.strip() for c in cells):
            continue
        where = f"row {len(out) + 1} (line {lineno})"
        if len(cells) != len(header):
            out.append((where, _CellCount(f"{len(cells)} cells for {len(header)} columns")))
            continue
        rec: dict[str, object] = {"units": "mm"}
        for h, c in zip(header, cells, strict=True):
            rec[h] = c.strip()
        for h in CSV_REQUIRED:  # numbers: convert here so the message shows the cell text
            if h in rec and rec[h] == "" and "family" in header:
                rec.pop(h)  # another family's row leaves the V's cells empty
                continue
            with contextlib.suppress(ValueError, KeyError):  # pydantic reports it
                rec[h] = float(str(rec[h]))
        for h in (*PARAMETER_COLUMNS, *FAMILY_COLUMNS):
            if h in rec and rec[h] == "":
                rec.pop(h)  # empty: not this row's family's parameter (or the default)
            elif h in PARAMETER_COLUMNS and h in rec:
                rec[h] = as_number(str(rec[h]))
        for h in LAYOUT_NAMES:
            if h in rec:
                if rec[h] == "":
                    rec.pop(h)  # empty cell: the vehicle's value
                    continue
                with contextlib.suppress(ValueError):
                    rec[h] = float(str(rec[h]))
        if "enforce_bounds" in rec:  # strict: anything else is refused by DesignFile
            rec["enforce_bounds"] = CSV_BOOLEANS.get(str(rec["enforce_bounds"]).lower(),
                                                     rec["enforce_bounds"])
        if not rec.get("name"):
            rec.pop("name", None)
        out.append((where, rec))
    return out


def load_batch(path: str | Path) -> list[BatchDesign]:
    """Read and validate a batch input file (.json or .csv) of designs today's beam models
    evaluate (open V in S355); see the module docstring. A row of another family or
    material is refused (`load_batch_all` keeps it)."""
    rows = load_batch_all(path)
    others = [d for d in rows if isinstance(d, FamilyDesign)]
    if others:
        _raise(Path(path), [f"{d.where} ({d.name}): family = {d.family!r}, material = "
                            f"{d.material!r}: rule '{REFUSED_RULE}'" for d in others])
    return [d for d in rows if isinstance(d, BatchDesign)]


def load_batch_all(path: str | Path) -> list[BatchDesign | FamilyDesign]:
    """Read and validate a batch input file, rows of any family and material, in order."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".json", ".csv"):
        raise BatchInputError(f"{path}: suffix {suffix!r}: rule 'input is .json or .csv'")
    text = read_text_file(path, "batch input")
    raws = _json_designs(path, text) if suffix == ".json" else _csv_designs(path, text)
    if not raws:
        raise BatchInputError(f"{path}: no designs: rule 'at least one design'")
    check_limit("rows", len(raws), f"{path}: designs")
    designs: list[BatchDesign | FamilyDesign] = []
    problems: list[str] = []
    for i, (where, raw) in enumerate(raws):
        if isinstance(raw, _CellCount):  # a CSV row with the wrong cell count
            problems.append(f"{where}: {raw}: rule 'one cell per header column'")
            continue
        d, errs = _validate(where, raw, default_name=f"design_{i + 1}")
        problems += errs
        if d is not None:
            designs.append(d)
    seen: set[str] = set()
    repeated: set[str] = set()
    for d in designs:  # linear: a 100 000-row batch is checked in milliseconds
        (repeated if d.name in seen else seen).add(d.name)
    dups = sorted(repeated)
    if dups:
        problems.append(f"name(s) {dups} used more than once: rule 'names are unique'")
    if problems:
        _raise(path, problems)
    return designs


def check_output_path(path: str | Path, inputs: tuple[str | Path, ...] = ()) -> Path:
    """The output path, checked before computing (`twistbeam.io.check_output_path`): .json
    or .csv, writable, not one of the inputs."""
    return _check_path(path, suffixes=(".json", ".csv"), inputs=inputs)


def check_families_on(rows: list[FamilyDesign], template: BeamTemplate) -> None:
    """Refuse (up front) family rows whose rules break on the vehicle's beam (the tube's
    flattened length against the beam's length)."""
    problems = []
    for d in rows:
        try:
            d.on(template)
        except InputError as e:
            problems.append(f"{d.where} ({d.name}): {e}")
    if problems:
        raise BatchInputError("family design(s) invalid on this vehicle's beam, nothing was "
                              "computed:\n  " + "\n  ".join(problems[:MAX_ERRORS_SHOWN]))


def merge_records(rows: list[BatchDesign | FamilyDesign], v_records: list[dict],
                  template: BeamTemplate) -> list[dict]:
    """Records in the input's order: the evaluated V rows' (`batch_records`, named with
    their family and material when the input named them) and the family rows' (mass only,
    `FamilyDesign.record`)."""
    by_name = {r["name"]: r for r in v_records}
    tagged = any(isinstance(d, FamilyDesign) or d.tagged for d in rows)
    out = []
    for d in rows:
        if isinstance(d, FamilyDesign):
            out.append(d.record(template))
            continue
        rec = by_name[d.name]
        if tagged:
            rec = {"name": rec["name"], "family": V_FAMILY, "material": "S355",
                   **{k: v for k, v in rec.items() if k != "name"}}
        out.append(rec)
    return out


def check_in_box(designs: list[BatchDesign], space=DESIGN_SPACE) -> None:
    """Refuse (up front) designs outside the design box: the batch evaluators work on the
    normalised box [-1, 1] (the surrogate is fitted there), so they would all fail later."""
    problems = []
    for d in designs:
        try:
            space.check_bounds(d.design)
        except DesignError as e:
            problems.append(f"{d.where} ({d.name}): {e}")
    if problems:
        shown = problems[:MAX_ERRORS_SHOWN]
        more = len(problems) - len(shown)
        raise BatchInputError(
            f"{len(problems)} design(s) outside the design box, nothing was computed: rule "
            "'batch evaluation works inside the box' (enforce_bounds = false is for section, "
            "mesh, fe and identify):\n  " + "\n  ".join(shown)
            + (f"\n  ... and {more} more" if more else ""))


def batch_space(designs: list[BatchDesign], vehicle_layout: Layout | None = None):
    """The design-vector space a batch needs: the section box plus every layout variable
    that some design sets (over its hard limits); the default section space if none does.
    vehicle_layout: the vehicle's own layout (`layout_of`; None: the baseline car)."""
    used = [n for n in LAYOUT_NAMES if any(n in d.layout.given() for d in designs)]
    return (all_free_space(vehicle_layout, layout_names=used) if used
            else default_space(vehicle_layout))


def batch_vectors(designs: list[BatchDesign], space=None) -> list[list[float]]:
    """Normalised design vectors of the designs in `space` (default: section only); layout
    variables a design does not set keep the vehicle's values."""
    if space is None or not space.has_layout:
        return [DESIGN_SPACE.to_normalised(d.design).tolist() for d in designs]
    vehicle = space.baseline_values()
    U = []
    for d in designs:
        missing = sorted(set(d.layout.given()) - set(space.names))
        if missing:
            raise BatchInputError(f"{d.where}: layout variable(s) {missing}: rule 'the "
                                  "evaluator's space must include every layout variable the "
                                  "batch sets (use batch_space)'")
        U.append(space.normalise({**vehicle, **d.design.as_mm(), **d.layout.given()}))
    return U


def batch_records(designs: list[BatchDesign], raws: list, case=None, space=None
                  ) -> list[dict]:
    """Result records of designs and their raw evaluations (None: not evaluated, e.g. the
    run was interrupted; such a record has error 'not evaluated'). space: as
    `batch_vectors` (its layout columns are written)."""
    records = []
    vehicle = space.baseline_values() if space is not None else {}
    for d, raw in zip(designs, raws, strict=True):
        u = DESIGN_SPACE.to_normalised(d.design).tolist()
        rec: dict[str, object] = {"name": d.name}
        rec.update({f"{n}_norm": v for n, v in zip(VARIABLES, u, strict=True)})
        rec.update({f"{n}_mm": v for n, v in d.design.as_mm().items()})
        if space is not None:
            rec.update({n: d.layout.given().get(n, vehicle[n]) for n in space.layout_names})
        if raw is None:
            rec["mass_kg"] = math.nan
            rec["error"] = NOT_EVALUATED
            records.append(rec)
            continue
        rec["mass_kg"] = raw.mass_kg
        rec.update(raw.responses)
        if case is not None and raw.ok:
            terms = case.terms(raw.responses)
            rec["f1_mass_kg"] = raw.mass_kg
            rec["f2_deviation"] = float(sum(terms))
            rec.update({f"term_{n}": t for n, t in zip(case.names, terms, strict=True)})
        rec["error"] = raw.error or ""
        records.append(rec)
    return records


NOT_EVALUATED = "not evaluated (the run was interrupted)"


def evaluate_batch(designs: list[BatchDesign], evaluator, case=None, progress: bool = False
                   ) -> list[dict]:
    """Evaluate designs with a raw evaluator (`problem.Evaluator` or an `EvaluationPool`).

    case: a `ResolvedCase` (f2 and its terms are added) or None.
    """
    # lazy: twistbeam.optimise.problem loads pymoo at import
    from twistbeam.optimise.problem import EvaluationPool

    space = getattr(evaluator, "space", None)
    U = batch_vectors(designs, space)
    with Progress("evaluating designs", len(U), enabled=progress) as bar:
        if isinstance(evaluator, EvaluationPool):
            raws = evaluator.map(U, progress=bar)
        else:
            raws = []
            for u in U:
                raws.append(evaluator(u))
                bar.advance(failed=not raws[-1].ok)
    return batch_records(designs, raws, case, space)


def write_batch(path: str | Path, records: list[dict], meta: dict | None = None) -> Path:
    """Write records as JSON ({"meta": ..., "results": [...]}) or CSV (flat rows)."""
    path = check_output_path(path)
    if path.suffix.lower() == ".json":
        clean = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                  for k, v in r.items()} for r in records]
        atomic_write_json(path, {"meta": meta or {}, "results": clean})
    else:
        # lazy: twistbeam.optimise.report loads pymoo at import
        from twistbeam.optimise.report import rows_to_csv

        atomic_write_text(path, rows_to_csv(records))
    return path
