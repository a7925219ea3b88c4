"""Which dense instants constraint generation adds (:meth:`DenseCheck.instants`)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from armswing.gait.paths.instants import instants
from armswing.gait.search.between import ADD_FRACTION, GAP, DenseCheck


def _check(excess: np.ndarray, grid: np.ndarray, factor: int) -> DenseCheck:
    s = instants((grid.size - 1) * factor + 1, "graded")
    return DenseCheck(s, excess.reshape(1, -1), ["friction"])


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 10_000), taken=st.integers(0, 5))
def test_added_instants_are_apart_and_cover_every_violation(seed, taken):
    """Every instant added is at least ``GAP`` of its grid interval away from the grid,
    from the instants taken before and from every other one added; the worst is
    among them unless it is that near the grid or those before; and every dense
    instant over the threshold is within that distance of one of them (so the next
    solve constrains the whole violated stretch)."""
    rng = np.random.default_rng(seed)
    grid, factor = instants(17, "graded"), 20
    check = _check(np.zeros(16 * factor + 1), grid, factor)
    # a violation confined to a few neighbouring intervals, as before an impact
    lo = rng.integers(1, check.s.size - 3 * factor)
    excess = np.zeros(check.s.size)
    excess[lo : lo + rng.integers(1, 3 * factor)] = rng.uniform(0.0, 40.0)
    excess *= rng.uniform(0.2, 1.0, excess.size)
    check = DenseCheck(check.s, excess.reshape(1, -1), ["friction"])
    old = rng.choice(check.s[1:-1], size=taken, replace=False)
    new = check.instants(grid=grid, taken=old)
    over = check.s[1:-1][excess[1:-1] > ADD_FRACTION]
    if over.size == 0:
        assert new.size == 0
        return

    def gap(s):
        j = np.clip(np.searchsorted(grid, s, side="right") - 1, 0, grid.size - 2)
        return GAP * (grid[j + 1] - grid[j])

    occupied = np.concatenate([grid, old, new])
    for s in over:
        assert np.min(np.abs(occupied - s)) < gap(s) * (1 + 1e-9)
    if new.size == 1 and np.min(np.abs(np.concatenate([grid, old]) - new[0])) < gap(new[0]):
        # every instant over the threshold was near a taken one: the worst alone
        assert new[0] == check.s[np.argmax(np.where(np.isin(check.s, over), excess, 0))]
        return
    for i, s in enumerate(new):
        others = np.concatenate([grid, old, np.delete(new, i)])
        assert np.min(np.abs(others - s)) >= gap(s) * (1 - 1e-9)
    worst = check.s[1:-1][np.argmax(excess[1:-1])]
    near_before = np.min(np.abs(np.concatenate([grid, old]) - worst)) < gap(worst) * (1 - 1e-9)
    assert near_before or worst in new


def test_without_a_grid_every_instant_over_the_threshold():
    """Without the problem's grid, every dense instant strictly inside the step whose
    violation is above the threshold (the ends are the grid's own)."""
    s = np.linspace(0.0, 1.0, 11)
    excess = np.array([[9.0, 0.2, 0.6, 3.0, 0.1, 0.0, 0.0, 0.0, 0.7, 0.0, 5.0]])
    np.testing.assert_array_equal(DenseCheck(s, excess, ["zmp"]).instants(), s[[2, 3, 8]])


def test_packed_violation_adds_few_instants():
    """A violation over every dense instant of four neighbouring intervals (held 1.2 m/s
    K = 31 added 76 such instants) adds at most ``1 / GAP - 1`` inside each."""
    grid, factor = instants(257, "graded"), 20
    s = instants(256 * factor + 1, "graded")
    excess = np.where((s > grid[-6]) & (s < grid[-2]), 41.0, 0.0)
    new = DenseCheck(s, excess.reshape(1, -1), ["friction"]).instants(grid=grid)
    inside = np.histogram(new, bins=grid)[0]
    assert inside.max() <= round(1 / GAP) - 1
    assert 4 <= new.size <= 4 * (round(1 / GAP) - 1)
