"""cpfleet's benchmark suite: the paper's evaluation and a race against other planners.

* :mod:`cpfleet.bench.paper`: Tables 2 and 3, Figs. 4, 5, 6 and 8 of the paper,
  measured on cpfleet (:func:`run_paper`).
* :mod:`cpfleet.bench.sweep`: the Fig. 4 regions x robots sweep as Dask tasks
  (:func:`run_sweep`), streamed into a CSV and resumable.
* :mod:`cpfleet.bench.peers`: Kairos and LPG-td on cpfleet's PDDL files, with
  every plan checked by cpfleet's checker and VAL (:func:`race`).
* :mod:`cpfleet.bench.tables`, :mod:`cpfleet.bench.plots`: CSV, markdown and
  figures.

The command line is ``cpfleet bench paper`` and ``cpfleet bench peers``.
"""

from cpfleet.bench.paper import EXPERIMENTS, PaperConfig, PaperReport, RunCache, run_paper
from cpfleet.bench.peers import (
    KairosPeer,
    LpgPeer,
    Peer,
    PeerPlan,
    PeerRun,
    RaceConfig,
    RaceReport,
    convert_lpg_plan,
    make_peers,
    race,
    run_peer_checked,
)
from cpfleet.bench.runs import RunRecord, Verdict, run_cpfleet, verify_plan
from cpfleet.bench.sweep import SweepPoint, SweepSummary, fig4_table, grid, run_point, run_sweep
from cpfleet.bench.tables import CsvSink, Table, read_csv, write_csv

__all__ = [
    "EXPERIMENTS",
    "CsvSink",
    "KairosPeer",
    "LpgPeer",
    "PaperConfig",
    "PaperReport",
    "Peer",
    "PeerPlan",
    "PeerRun",
    "RaceConfig",
    "RaceReport",
    "RunCache",
    "RunRecord",
    "SweepPoint",
    "SweepSummary",
    "Table",
    "Verdict",
    "convert_lpg_plan",
    "fig4_table",
    "grid",
    "make_peers",
    "race",
    "read_csv",
    "run_cpfleet",
    "run_paper",
    "run_peer_checked",
    "run_point",
    "run_sweep",
    "verify_plan",
    "write_csv",
]
