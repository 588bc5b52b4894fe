"""Recover planar coordinates from a table of distances.

PDDL problems of the oil-platform domain state only ``(distance a b)`` facts.
cpfleet needs coordinates for clustering goals into regions and for plots, so
:func:`recover_coordinates` embeds the waypoints in the plane by classical
multidimensional scaling (Torgerson scaling, scikit-learn's
:class:`~sklearn.manifold.ClassicalMDS`).  When the distances are Euclidean
distances of points in the plane the embedding reproduces them exactly (up to a
rigid motion); otherwise it is the best rank-2 approximation in the
least-squares sense of the double-centred squared distances.  Travel never uses
these coordinates: a mission read from such a problem keeps the given distances
as its distance table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

__all__ = ["COORDINATE_DECIMALS", "complete_distance_matrix", "recover_coordinates"]

#: Decimals kept in recovered coordinates (sub-micrometre; removes round-off noise).
COORDINATE_DECIMALS = 6


def complete_distance_matrix(
    names: Sequence[str], distances: Mapping[tuple[str, str], float]
) -> NDArray[np.float64]:
    """The symmetric ``n x n`` matrix of ``distances`` over ``names``, with gaps filled.

    ``D[i, j]`` is the mean of ``d(a, b)`` and ``d(b, a)`` when both are given,
    else the one that is given; the diagonal is 0.  Pairs with no entry get the
    length of the shortest path through given entries; pairs in different
    connected components get twice the largest finite distance (1 when there is
    none), which keeps the components apart.  Entries naming other points are
    ignored.

    Raises
    ------
    ValueError
        When ``names`` repeats a name or a distance is negative or not finite.
    """
    index = {name: i for i, name in enumerate(names)}
    if len(index) != len(names):
        raise ValueError("names must be unique")
    n = len(names)
    total = np.zeros((n, n))
    count = np.zeros((n, n))
    for (a, b), d in distances.items():
        if not (math.isfinite(d) and d >= 0):
            raise ValueError(f"distance {a} -> {b} must be a finite number >= 0, got {d!r}")
        if a not in index or b not in index or a == b:
            continue
        i, j = index[a], index[b]
        total[i, j] += d
        total[j, i] += d
        count[i, j] += 1
        count[j, i] += 1
    known = count > 0
    matrix = np.full((n, n), np.inf)
    matrix[known] = total[known] / count[known]
    np.fill_diagonal(matrix, 0.0)
    if not known.all():
        from scipy.sparse.csgraph import shortest_path

        graph = np.where(known, matrix, 0.0)
        # Zero-length given edges must stay edges: a dense csgraph treats 0 as "no edge".
        graph[known & (graph == 0.0)] = np.finfo(float).tiny
        paths = shortest_path(graph, method="D", directed=False)
        missing = ~known
        matrix[missing] = paths[missing]
        np.fill_diagonal(matrix, 0.0)
        finite = np.isfinite(matrix)
        if not finite.all():
            largest = float(matrix[finite].max()) if finite.any() else 0.0
            matrix[~finite] = 2.0 * largest if largest > 0 else 1.0
    result: NDArray[np.float64] = matrix
    return result


def recover_coordinates(
    names: Sequence[str], distances: Mapping[tuple[str, str], float]
) -> dict[str, tuple[float, float]]:
    """Planar coordinates whose Euclidean distances approximate ``distances``.

    Parameters
    ----------
    names
        The points to place, in order.
    distances
        ``{(a, b): d}``; see :func:`complete_distance_matrix` for how gaps and
        asymmetric entries are handled.

    Returns
    -------
    dict
        ``{name: (x, y)}``, centred on the centroid, rounded to
        :data:`COORDINATE_DECIMALS`.  The result is deterministic: each axis is
        oriented so that the first point off it has a positive coordinate.  Axes
        with no positive spread (collinear or non-Euclidean data) are 0.

    Raises
    ------
    ValueError
        As :func:`complete_distance_matrix`.
    """
    matrix = complete_distance_matrix(names, distances)
    n = len(names)
    if n == 0:
        return {}
    if n == 1:
        return {names[0]: (0.0, 0.0)}
    # imported here: scikit-learn takes a second to load, and only this function needs it
    from sklearn.manifold import ClassicalMDS

    with np.errstate(invalid="ignore"):
        embedding = ClassicalMDS(n_components=2, metric="precomputed").fit_transform(matrix)
    embedding = np.nan_to_num(np.asarray(embedding, dtype=float), nan=0.0)
    embedding = np.round(embedding, COORDINATE_DECIMALS) + 0.0
    for axis in range(embedding.shape[1]):
        column = embedding[:, axis]
        nonzero = np.flatnonzero(column)
        if nonzero.size and column[nonzero[0]] < 0:
            embedding[:, axis] = -column + 0.0
    return {name: (float(embedding[i, 0]), float(embedding[i, 1])) for i, name in enumerate(names)}
