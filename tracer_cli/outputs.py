"""The command line's output files: checked before the map runs, written all or nothing.

Every ``--json``, ``--graphml``, ``--plot`` (and ``--html``) path is checked
first: not a folder or a device, a known extension, a folder that exists and
is writable, or can be created (said on stderr).  After the map, each file is
written to a temporary file beside its target; only when every one is
complete are they moved into place (``os.replace``).  If one fails, none of
the run's outputs replace anything and the old files stay byte-identical.
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from tracer.base.errors import InvalidInputError, TracerError

__all__ = ["OutputError", "Output", "check_outputs", "commit", "PLOT_EXTENSIONS"]

#: Extensions a plot may have (matplotlib's formats without a display).
PLOT_EXTENSIONS = (".png", ".pdf", ".svg", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff", ".webp", ".pgf")
#: Extensions of the other outputs.
EXTENSIONS = {"json": (".json",), "graphml": (".graphml", ".xml"), "plot": PLOT_EXTENSIONS, "html": (".html", ".htm")}


class OutputError(TracerError):
    """An output file cannot be written (exit code 4)."""


@dataclass(frozen=True)
class Output:
    """One output of a run: its option (``"json"``, ...), its path and how to write it."""

    option: str
    path: Path
    write: Callable[[Path], None]


def _first_existing(path: Path) -> Path:
    for parent in [path, *path.parents]:
        if parent.exists():
            return parent
    return Path(".")


def check_output_path(option: str, path: Path) -> list[Path]:
    """Refuse a path that cannot be written; the folders that will have to be created.

    Raises
    ------
    InvalidInputError
        For an unknown extension (bad input, exit 2).
    OutputError
        For a folder, a device, a parent that is a file, a read-only folder (exit 4).
    """
    if path.exists():
        if path.is_dir():
            raise OutputError(f"--{option} {path}: is a folder; give a file name inside it")
        if not path.is_file():
            raise OutputError(f"--{option} {path}: is not a regular file (a device or a pipe); give a file path")
    allowed = EXTENSIONS.get(option, ())
    if allowed and path.suffix.lower() not in allowed:
        raise InvalidInputError(f"--{option} {path}: unknown extension {path.suffix or '(none)'!r}; "
                                f"give one of {', '.join(allowed)}")
    parent = path.parent
    existing = _first_existing(parent)
    if not existing.is_dir():
        raise OutputError(f"--{option} {path}: {existing} is a file, not a folder")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"--{option} {path}: the folder {existing} is not writable")
    if existing == parent or existing.resolve() == parent.resolve():
        try:  # the only sure test: create and remove a file there (root passes os.access on /proc)
            fd, probe = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".probe", dir=parent)
            os.close(fd)
            os.unlink(probe)
        except OSError as exc:
            raise OutputError(f"--{option} {path}: cannot create a file in {parent} ({exc.strerror or exc})") from None
    missing = []
    for folder in [parent, *parent.parents]:
        if folder == existing or folder.exists():
            break
        missing.append(folder)
    return list(reversed(missing))


def check_outputs(paths: Sequence[tuple[str, Path | None]], *, quiet: bool = False) -> None:
    """Check every output path before the map runs (see :func:`check_output_path`); two outputs may not share a path."""
    seen: dict[str, str] = {}
    for option, path in paths:
        if path is None:
            continue
        key = os.path.abspath(path)
        if key in seen:
            raise InvalidInputError(f"--{option} {path}: the same file as --{seen[key]}; give each output its own path")
        seen[key] = option
        check_output_path(option, Path(path))


def commit(outputs: Sequence[Output], *, quiet: bool = False) -> list[str]:
    """Write every output to a temporary file beside it, then move them all into place; the paths written.

    Raises
    ------
    OutputError
        If any output cannot be written; no target has been replaced then.
    """
    temps: list[tuple[Path, Path]] = []
    created: list[Path] = []
    try:
        for out in outputs:
            for folder in check_output_path(out.option, out.path):
                try:
                    folder.mkdir()
                except OSError as exc:
                    raise OutputError(f"--{out.option} {out.path}: cannot create the folder {folder} "
                                      f"({exc.strerror or exc})") from None
                created.append(folder)
                if not quiet:
                    print(f"tracer: created the folder {folder}", file=sys.stderr)
            try:
                fd, name = tempfile.mkstemp(prefix=f".{out.path.name}.", suffix=f".tmp{out.path.suffix}",
                                            dir=out.path.parent)
                os.close(fd)
                tmp = Path(name)
                temps.append((tmp, out.path))
                out.write(tmp)
                with open(tmp, "rb") as f:
                    os.fsync(f.fileno())
            except OSError as exc:
                raise OutputError(f"--{out.option} {out.path}: cannot write it ({exc.strerror or exc}); "
                                  f"no output of this run was written") from None
        for tmp, target in temps:
            mode = target.stat().st_mode & 0o7777 if target.exists() else 0o666 & ~_umask()
            with contextlib.suppress(OSError):
                os.chmod(tmp, mode)
        for tmp, target in temps:
            os.replace(tmp, target)
        return [str(out.path) for out in outputs]
    finally:
        for tmp, _ in temps:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
