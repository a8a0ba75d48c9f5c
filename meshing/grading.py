"""Geometric grading of cell sizes along one direction of a structured block."""

from __future__ import annotations

import math

from .params import MeshConfigError


def growth_ratio(length: float, n_cells: int, first_cell: float) -> float:
    """Ratio r >= 1 of a geometric series of ``n_cells`` sizes that starts with
    ``first_cell`` and adds up to ``length``: first_cell * (r**n - 1) / (r - 1) = length.

    When ``n_cells`` uniform cells are already no larger than ``first_cell``, no grading
    is needed and the ratio is 1 (uniform cells).
    """
    if n_cells * first_cell >= length * (1 - 1e-12):
        return 1.0

    def total(r: float) -> float:
        return first_cell * n_cells if r == 1.0 else first_cell * (r**n_cells - 1) / (r - 1)

    lo, hi = 1.0, 2.0
    while total(hi) < length:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if total(mid) < length:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def graded_cells(length: float, n_cells: int, first_cell: float, max_growth: float,
                 entry: str) -> float:
    """Growth ratio for a region of ``n_cells`` graded from ``first_cell`` at its fine end.

    Fails, naming ``entry`` (the cell-count entry to raise), when the ratio of
    neighbouring cells would exceed ``max_growth``; the message gives the count needed.
    """
    r = growth_ratio(length, n_cells, first_cell)
    if r > max_growth * (1 + 1e-12):
        needed = n_cells
        while growth_ratio(length, needed, first_cell) > max_growth:
            needed += 1
        raise MeshConfigError(
            entry,
            f"{n_cells} cells over {length:g} m graded from {first_cell:g} m would need a "
            f"growth ratio of {r:.3f} between neighbouring cells, above max_growth = "
            f"{max_growth:g}; use at least {needed} cells (or raise max_growth)")
    return r


def node_fractions(n_cells: int, ratio: float) -> list[float]:
    """Positions 0..1 of the n_cells + 1 nodes of a geometric series with ``ratio``."""
    if math.isclose(ratio, 1.0):
        return [i / n_cells for i in range(n_cells + 1)]
    total = (ratio**n_cells - 1) / (ratio - 1)
    return [(ratio**i - 1) / (ratio - 1) / total for i in range(n_cells + 1)]
