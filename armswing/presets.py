"""How hard a search looks for the best gait: the presets of ``solver.search``, in one
place (the configuration checks their names, the search follows them).

``solver.search`` picks a preset (:data:`PRESETS`):

- ``quick`` (the default): ``solver.starts`` generated starts (the nominal gait,
  gaits drawn space-filling over their features, perturbations of the nominal
  one), each screened, the ``solver.refine`` best distinct ones refined;
- ``thorough``: four times the starts, at least four refinements, and *cross-mode
  seeds*: the other two arm modes are solved (quick) at the same speed and their
  optima, mapped to this mode (:func:`armswing.gait.search.optima.convert_params`),
  are extra starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class SearchPreset:
    """What a ``solver.search`` preset does.

    Attributes
    ----------
    starts_factor : int
        Generated starts: this times ``solver.starts``.
    min_refine : int
        Refinements: at least this many (``solver.refine`` if larger).
    cross_mode : bool
        Solve the other arm modes first and start from their optima.
    """

    starts_factor: int
    min_refine: int
    cross_mode: bool


#: the presets of ``solver.search``
PRESETS: dict[str, SearchPreset] = {
    "quick": SearchPreset(starts_factor=1, min_refine=1, cross_mode=False),
    "thorough": SearchPreset(starts_factor=4, min_refine=4, cross_mode=True),
}


def preset(solver_cfg) -> SearchPreset:
    """The preset of a ``solver`` section."""
    return PRESETS[solver_cfg.search]


def generated_starts(solver_cfg, from_atlas: int = 0) -> tuple[int, int]:
    """How many starts a search generates, beside ``from_atlas`` starts taken from an
    atlas: ``(quick, total)``. The atlas's starts count among ``solver.starts``, of
    which at least half are generated (``quick``); a preset with more starts
    generates ``starts_factor - 1`` times ``solver.starts`` more (``total``)."""
    starts = int(solver_cfg.starts)
    quick = max(starts - from_atlas, math.ceil(starts / 2))
    return quick, quick + (preset(solver_cfg).starts_factor - 1) * starts


def refinements(solver_cfg) -> int:
    """Number of screened optima refined under the section's preset."""
    return max(int(solver_cfg.refine), preset(solver_cfg).min_refine)
