"""Argument checks and parser tweaks that several sub-commands share.

The sub-command modules import these from here, never from one another, so
that each command module depends only on the frame and on cpfleet itself.
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from cpfleet.exceptions import CpfleetInputError

__all__ = ["allow_negative_pairs", "check_domain_file"]


def check_domain_file(path: Path) -> None:
    """Read and parse ``path``; it must declare the actions cpfleet's plans use.

    Raises
    ------
    CpfleetInputError
        When the file is missing, unreadable, not PDDL, malformed, or lacks an
        action (or has another parameter count) that cpfleet's plans use.
    """
    from cpfleet.pddl.domain import read_domain
    from cpfleet.resources import domain_path

    if path.is_dir():
        raise CpfleetInputError(f"--domain: {path} is a directory, not a PDDL domain file")
    domain = read_domain(path)
    reference = read_domain(domain_path())
    theirs = {name: len(a.parameters) for name, a in domain.actions.items()}
    missing = [
        f"{name} ({len(a.parameters)} parameters)"
        for name, a in reference.actions.items()
        if theirs.get(name) != len(a.parameters)
    ]
    if missing:
        raise CpfleetInputError(
            f"domain {domain.name!r} is not an oil-platform domain cpfleet can plan for: "
            f"it lacks {', '.join(missing[:4])}" + (" ..." if len(missing) > 4 else ""),
            source=path,
            field="--domain",
        )


#: A number pair with a negative first component: ``-0.05,0``, ``-.1,-2e-2``.
_NEGATIVE_PAIR = r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*,"


def allow_negative_pairs(parser: argparse.ArgumentParser) -> None:
    """Let ``parser`` read ``--current -0.05,0``: a value with a negative first number.

    argparse takes an argument beginning with ``-`` for an option unless it
    looks like a negative number; the parser's test of that
    (``_negative_number_matcher``) is widened to number pairs.  The parser
    has no option that looks like a number, so nothing else changes.
    """
    matcher = getattr(parser, "_negative_number_matcher", None)
    if matcher is not None:
        parser._negative_number_matcher = re.compile(f"(?:{matcher.pattern})|(?:{_NEGATIVE_PAIR})")
