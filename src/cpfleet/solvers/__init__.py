"""Solver back ends of cpfleet's planner (OR-Tools CP-SAT in :mod:`cpfleet.solvers.ortools`)."""
