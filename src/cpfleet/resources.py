"""Locate the data files bundled with cpfleet: mission presets and PDDL domains.

In an installed wheel they live in ``cpfleet/_bundled/{models,pddl}``; in a
source checkout (editable install) they are the top-level ``models/`` and
``pddl/`` folders of the repository.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["bundled_dir", "domain_path", "models_dir", "pddl_dir"]

_PACKAGE_DIR = Path(__file__).resolve().parent


def bundled_dir(kind: str) -> Path:
    """The folder holding bundled ``kind`` files (``"models"`` or ``"pddl"``)."""
    installed = _PACKAGE_DIR / "_bundled" / kind
    if installed.is_dir():
        return installed
    checkout = _PACKAGE_DIR.parent.parent / kind
    if checkout.is_dir():
        return checkout
    raise FileNotFoundError(f"cpfleet's bundled {kind!r} folder is missing from the installation")


def models_dir() -> Path:
    """Folder of the bundled mission presets (JSON)."""
    return bundled_dir("models")


def pddl_dir() -> Path:
    """Folder of the bundled PDDL domain files."""
    return bundled_dir("pddl")


def domain_path(name: str = "cpfleet_domain.pddl") -> Path:
    """Path of a bundled PDDL domain file (default: cpfleet's own domain)."""
    path = pddl_dir() / name
    if not path.is_file():
        raise FileNotFoundError(f"no bundled PDDL domain {name!r} in {pddl_dir()}")
    return path
