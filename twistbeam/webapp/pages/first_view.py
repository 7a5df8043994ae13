"""The Design tab as a new page first shows it, sent inside the page's layout.

The default vehicle's baseline at the stroke view's initial settings is drawn once when the
server starts (`first_view`) and every new page's layout carries it: the responses table, the
three figures, the message and the Verify tab's design line arrive with the page instead of
after a callback round trip (issue 27: the first page load to the responses table). It is
the same `design_page.design_view` the callback draws, so the numbers are the ones a
callback would show; nothing of it belongs to a session (one per server, read-only)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from twistbeam.webapp import tables
from twistbeam.webapp.figures import Figure
from twistbeam.webapp.pages import design as design_page
from twistbeam.webapp.pages import verify as verify_page
from twistbeam.webapp.session import DEFAULT_VEHICLE, SessionState, Workspace


@dataclass(frozen=True)
class FirstView:
    """What the Design tab's components hold when a new page is laid out (their initial
    props); `store`: the ``current-design`` store, with the figures' drawn keys so that the
    first slider change sends patches."""

    message: str
    section: Figure
    suspension: Figure
    kc: Figure
    table: Any
    store: dict[str, Any]
    verify_text: str


def first_view(ws: Workspace, names: Sequence[str], stroke_mm: float) -> FirstView:
    """The baseline of the default vehicle, opposite stroke `stroke_mm`, true scale, no
    constraints (their margins follow from `update_margins` once the Optimise tab's
    constraints are resolved, as after any design change)."""
    engine = ws.engine(DEFAULT_VEHICLE)
    sess = SessionState(id="first-view")  # the default vehicle: what a new session has
    v = design_page.design_view(ws, sess, design_page.Choice(engine.space.baseline(), None),
                                names, stroke_mm, "opposite", 1.0, [], same_design=False,
                                # cells, not `responses_view`'s one Markdown: that one waits
                                # for its script chunk, which loads after the page's
                                table_as=tables.responses_table)
    assert v.section is not None  # drawn: not a stroke-only change
    keys = {name: design_page.drawn_key(fig, sess, v.current)
            for name, fig in (("section", v.section), ("suspension", v.suspension),
                              ("kc", v.kc))}
    return FirstView(v.message, v.section, v.suspension, v.kc, v.table,
                     {**v.current.store(), "constraints": [], "drawn": keys},
                     verify_page.design_text(v.current))
