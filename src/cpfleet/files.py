"""Safe file output: atomic writes and checks of output locations.

Every file cpfleet writes (plans, reports, problems, missions, plots) goes
through :func:`atomic_output` or :func:`write_text_atomic`: the content is
written to a temporary file in the target's own folder, flushed to disk and
then renamed over the target (:func:`os.replace`, atomic on POSIX and
Windows).  An interrupted or failed run therefore leaves either the old file
or the complete new one, never a half-written file.  A target that is a
symbolic link is written through: the file it points to is replaced and the
link stays.  A new file gets the permissions ``0o666 & ~umask``, a replaced
file keeps its mode.

:func:`check_output_path` and :func:`check_distinct_paths` let a command
validate every output location before it spends its time limit.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path

from cpfleet.exceptions import CpfleetInputError

__all__ = [
    "atomic_output",
    "check_distinct_paths",
    "check_output_folder",
    "check_output_path",
    "write_text_atomic",
]


def _target(path: str | os.PathLike[str]) -> Path:
    """The file a write to ``path`` really replaces (symbolic links followed)."""
    return Path(os.path.realpath(os.fspath(path)))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path to write; on success it replaces ``path`` atomically.

    The temporary file lies in the target's folder and keeps the target's
    suffix (so that writers choosing a format by suffix, such as
    :meth:`matplotlib.figure.Figure.savefig`, pick the right one).  When the
    ``with`` block raises (including :class:`KeyboardInterrupt`) the temporary
    file is removed and ``path`` is left as it was.
    """
    target = _target(path)
    fd, name = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}"
    )
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        try:
            mode = target.stat().st_mode & 0o7777
        except FileNotFoundError:
            mode = 0o666 & ~_umask()
        os.chmod(tmp, mode)
        with open(tmp, "rb") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_text_atomic(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically (see :func:`atomic_output`)."""
    with atomic_output(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def check_output_path(path: str | os.PathLike[str], option: str) -> Path:
    """Check that a file can be written at ``path``; return it resolved.

    Parameters
    ----------
    path
        The output file.
    option
        The option or parameter that named it (``"--plan-out"``), quoted by
        the error.

    Raises
    ------
    CpfleetInputError
        When ``path`` is empty, is a directory, or its folder does not exist,
        is not a folder or is not writable.
    """
    text = os.fspath(path)
    if not text.strip():
        raise CpfleetInputError(f"{option}: the output path is empty", field=option)
    target = _target(text)
    if target.is_dir():
        raise CpfleetInputError(f"{option} {text}: is a directory, not a file", field=option)
    folder = target.parent
    if not folder.exists():
        raise CpfleetInputError(
            f"{option} {text}: the folder {folder} does not exist", field=option
        )
    if not folder.is_dir():
        raise CpfleetInputError(f"{option} {text}: {folder} is not a folder", field=option)
    if not _can_create_in(folder):
        raise CpfleetInputError(
            f"{option} {text}: the folder {folder} is not writable", field=option
        )
    return target


def check_output_folder(path: str | os.PathLike[str], option: str) -> Path:
    """Check that ``path`` is (or can be created as) a writable folder; return it resolved.

    Raises
    ------
    CpfleetInputError
        When ``path`` is empty or a file, or the nearest existing folder on
        its way is not writable.
    """
    text = os.fspath(path)
    if not text.strip():
        raise CpfleetInputError(f"{option}: the output folder is empty", field=option)
    target = _target(text)
    if target.exists() and not target.is_dir():
        raise CpfleetInputError(f"{option} {text}: is a file, not a folder", field=option)
    existing = target
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir() or not _can_create_in(existing):
        raise CpfleetInputError(
            f"{option} {text}: the folder {existing} is not writable", field=option
        )
    return target


def check_distinct_paths(
    inputs: Mapping[str, str | os.PathLike[str] | None],
    outputs: Mapping[str, str | os.PathLike[str] | None],
) -> None:
    """Refuse an output that would overwrite an input or another output.

    Paths are compared after resolving symbolic links and ``..``, and by
    device and inode for files that exist (hard links).  ``None`` entries and
    ``"-"`` (standard input or output) are skipped.

    Parameters
    ----------
    inputs, outputs
        ``{option: path}``, e.g. ``{"MISSION": "x.json"}`` and
        ``{"--plan-out": "x.json"}``.

    Raises
    ------
    CpfleetInputError
        Naming both options and the path.
    """
    seen: list[tuple[str, Path, str, bool]] = []
    for is_output, table in ((False, inputs), (True, outputs)):
        for option, raw in table.items():
            if raw is None or os.fspath(raw) in ("", "-"):
                continue
            target = _target(raw)
            for other, other_target, other_raw, other_is_output in seen:
                if not (is_output or other_is_output):
                    continue
                if _same_file(target, other_target):
                    what = "another output" if other_is_output else "an input"
                    raise CpfleetInputError(
                        f"{option} {os.fspath(raw)} is the same file as {other} "
                        f"{other_raw}: it would overwrite {what}",
                        field=option,
                    )
            seen.append((option, target, os.fspath(raw), is_output))


def _can_create_in(folder: Path) -> bool:
    """Whether a file can be created in ``folder``: tried, not guessed.

    Permission bits do not tell (root ignores them; a read-only file system
    or ``/proc`` refuses everyone), so a temporary file is created and removed.
    """
    try:
        fd, name = tempfile.mkstemp(dir=folder, prefix=".cpfleet-probe-")
    except OSError:
        return False
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)
    return True


def _same_file(a: Path, b: Path) -> bool:
    if a == b:
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False
