"""The CP-SAT back end: the mission as routing circuits with time, energy and storage.

Modules: :mod:`.network` (graphs and integer data), :mod:`.variables`,
:mod:`.constraints` (one method per constraint family), :mod:`.bounds` (copy
counts and redundant lower-bound constraints), :mod:`.relaxation` (the
routing relaxation's lower bound), :mod:`.ordering` (storage-aware relaxed
orders for better hints), :mod:`.objective`, :mod:`.model` (the builder),
:mod:`.assignment` (hints and decoding), :mod:`.decomposition` (per-AUV
subproblems) and :mod:`.solve` (running CP-SAT).
"""

from cpfleet.solvers.ortools.model import BuiltModel, CpModelBuilder
from cpfleet.solvers.ortools.solve import (
    CpOutcome,
    CpStatus,
    ProgressEvent,
    TracePoint,
    build_model,
    check_hint,
    solve_cp,
)

__all__ = [
    "BuiltModel",
    "CpModelBuilder",
    "CpOutcome",
    "CpStatus",
    "ProgressEvent",
    "TracePoint",
    "build_model",
    "check_hint",
    "solve_cp",
]
