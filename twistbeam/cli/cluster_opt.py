"""The `--cluster` option shared by campaign, evaluate and optimise (docs/cluster.md)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import typer

from twistbeam.cli.app import UserError, print_error
from twistbeam.executor import CLUSTER_HELP, ClusterError, ClusterInputError, parse_cluster


def cluster_option() -> str | None:
    """`--cluster ADDRESS|local:N` (typer option default)."""
    return typer.Option(None, "--cluster", help=CLUSTER_HELP)


def checked(cluster: str | None) -> str | None:
    """Validate `--cluster` before any computation (one-line error, exit 2)."""
    try:
        parse_cluster(cluster)
    except ClusterInputError as e:
        raise UserError(str(e)) from None
    return cluster


@contextlib.contextmanager
def cluster_errors() -> Iterator[None]:
    """A cluster problem (no scheduler, lost scheduler, version mismatch) as one line: exit 2
    for what the user fixes in the set-up (a version mismatch), 1 for a lost scheduler."""
    try:
        yield
    except ClusterError as e:
        print_error(str(e))  # plain text: an address or message is never read as markup
        raise typer.Exit(2 if isinstance(e, ValueError) else 1) from None
