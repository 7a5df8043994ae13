"""The `twistbeam` Typer application and its shared helpers.

Each topic registers its commands in its own module of this package (`section_cmd`, ...);
`twistbeam.cli.main` imports them all. Errors a user can fix (bad design, bad file) are
printed as one clear message and exit with status 2, before any long computation.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from pathlib import Path
from typing import Any

import typer
from rich.console import Console

from twistbeam.errors import InputError

app = typer.Typer(
    help="Design the torsion beam of a twist-beam rear suspension: section, nonlinear shell FE "
    "virtual tests, lumped-compliance linkage model, K&C tests, surrogate and optimisation.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
validate_app = typer.Typer(help="Validation studies that write reports (markdown + PNG).",
                           no_args_is_help=True)
app.add_typer(validate_app, name="validate")

console = Console()
# no wrapping: error lines must stay greppable and copy-pasteable
err_console = Console(stderr=True, soft_wrap=True)


class UserError(InputError):
    """An input problem the user can fix; printed without a traceback."""


def user_errors(func: Callable[..., Any]) -> Callable[..., Any]:
    """Turn ValueError-family input errors into one clear line and exit status 2."""
    from twistbeam.errors import InputError

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (UserError, InputError) as e:  # every user-fixable input error
            err_console.print(f"[bold red]error:[/] {e}", highlight=False)
            raise typer.Exit(2) from None

    return wrapper


def resolve_design(design: Path | None, normalised: str | None):
    """The design from --design FILE or --normalised a,b,c,d (baseline if neither)."""
    from twistbeam.design import DESIGN_SPACE, load_design, parse_normalised

    if design is not None and normalised is not None:
        raise UserError("give either --design or --normalised, not both")
    if design is not None:
        return load_design(design)
    if normalised is not None:
        return parse_normalised(normalised)
    return DESIGN_SPACE.baseline()
