"""The one exception hierarchy of twistbeam.

Every error twistbeam raises on purpose derives from `TwistbeamError`. `InputError` marks
problems the user can fix (a bad design, file, option or output path): the CLI prints it as
one line (field, value, rule) and exits with status 2, without a traceback. Other
`TwistbeamError`s (a solver that did not converge, a corrupt cache) are printed the same
way but exit with status 1. The CLI catches the base once (`twistbeam.cli.app`).
"""

from __future__ import annotations


class TwistbeamError(Exception):
    """Base of every error twistbeam raises on purpose."""


class InputError(TwistbeamError, ValueError):
    """An input the user can fix; the message names the field, the value and the rule."""


class SolverError(TwistbeamError, RuntimeError):
    """A numerical analysis (FE, multibody) failed; the message says which and where."""
