"""A previous result's gait as a start of a new search (armswing-opt's seed from an earlier run).

The decision vector of an earlier ``result.json``, read with the checked reader
(:mod:`armswing.gait.results.result_file`), is handed to :func:`armswing.gait.search.solve.solve`
as a seed: it is solved first, like a cross-mode seed, next to the configured
multi-start. Only a gait of the same arm mode, model size and decision layout can
start the search; anything else is refused before any work, as one
:class:`~armswing.gait.results.result_file.ResultFileError` line naming the file and key.
"""

from __future__ import annotations

import math
from pathlib import Path

from armswing.gait.results.result_file import (
    ResultFileError,
    read_result_document,
    result_from_document,
)

#: origin of the start made from the earlier result (``StartOutcome.origin``)
ORIGIN = "seed:init-from"


def previous_params(folder: str | Path, mode: str, n: int, size: int) -> list[float]:
    """The decision vector of the result in ``folder``, checked against the new problem.

    Parameters
    ----------
    folder : path
        A result folder (its ``result.json`` is read; figures and trajectory are not
        needed).
    mode : str
        The arm mode of the problem to start (the result must have the same).
    n : int
        Its number of single-support coordinates (8: nine links, 6: seven).
    size : int
        The length of its decision vector.

    Raises
    ------
    ResultFileError
        When the folder or its ``result.json`` is missing or malformed, or the gait
        is of another mode, model size or layout, or has no finite decision vector.
    """
    folder = Path(folder)
    if not folder.is_dir():
        got = "not a folder" if folder.exists() else "no such folder"
        raise ResultFileError(str(folder), "", "a result folder", got)
    path = folder / "result.json"
    if not path.is_file():
        raise ResultFileError(str(folder), "", "a result folder", "no result.json")
    result = result_from_document(read_result_document(path), str(path))
    if result.mode != mode:
        expected = f"a {mode!r} gait (the mode of the new problem)"
        raise ResultFileError(str(path), "mode", expected, repr(result.mode))
    if result.n != n:
        expected = f"a gait of the {n + 1}-link model (n = {n})"
        raise ResultFileError(str(path), "n", expected, str(result.n))
    params = [float(v) for v in result.params or []]
    if not params:
        raise ResultFileError(str(path), "params", "a decision vector", "none (no gait)")
    if len(params) != size:
        expected = f"{size} entries (the new problem's decision layout)"
        raise ResultFileError(str(path), "params", expected, f"{len(params)}")
    if not all(math.isfinite(v) for v in params):
        raise ResultFileError(str(path), "params", "finite numbers", "a NaN or infinity")
    return params
