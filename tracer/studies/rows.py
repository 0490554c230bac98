"""The study's CSV: one row per design, appended and flushed as each completes, read back to resume.

Values are written so that they read back equal: floats by ``repr`` (17
significant digits, ``nan``), booleans as ``true`` / ``false``, lists as JSON.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
from pathlib import Path
from typing import Any, Iterable

from tracer.base.errors import InvalidInputError

__all__ = ["format_value", "parse_value", "RowWriter", "read_rows"]

_INT = re.compile(r"^-?[0-9]+$")


def format_value(value: Any) -> str:
    """A cell's text.

    >>> [format_value(v) for v in (True, 3, 0.1, float("nan"), [1, 2.5], "ok")]
    ['true', '3', '0.1', 'nan', '[1, 2.5]', 'ok']
    """
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple, dict)):
        return json.dumps(value)
    if hasattr(value, "item"):  # numpy scalars
        return format_value(value.item())
    return str(value)


def parse_value(text: str) -> Any:
    """The value of a cell written by :func:`format_value`.

    >>> [parse_value(t) for t in ("true", "3", "0.1", "[1, 2.5]", "ok")]
    [True, 3, 0.1, [1, 2.5], 'ok']
    >>> math.isnan(parse_value("nan"))
    True
    """
    if text in ("true", "false"):
        return text == "true"
    if _INT.match(text):
        return int(text)
    if text[:1] in "[{":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return float(text)
    except ValueError:
        return text


def read_rows(path: Path, columns: list[str], repair: bool = True) -> list[dict[str, Any]]:
    """The rows already in ``path`` (none if it does not exist); checks the header against ``columns``.

    A last line cut short (the run died while writing it) is dropped, and with
    ``repair`` cut from the file, so the design is run again.

    Raises
    ------
    InvalidInputError
        When the file's columns differ from the study's.
    """
    if not path.exists() or path.stat().st_size == 0:
        return []
    data = path.read_bytes()
    if not data.endswith(b"\n"):
        cut = data.rfind(b"\n") + 1
        data = data[:cut]
        if repair:
            with open(path, "r+b") as fh:
                fh.truncate(cut)
    reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""))
    header = next(reader, None)
    if header is None:
        return []
    if header != columns:
        raise InvalidInputError(
            f"{str(path)!r} has the columns {header}, not this study's {columns}: give another output, "
            "or run without --resume and with --overwrite to start it again")
    rows = []
    for cells in reader:
        if len(cells) != len(columns):
            continue  # a damaged line: its design runs again
        rows.append({c: parse_value(v) for c, v in zip(columns, cells)})
    return rows


class RowWriter:
    """Appends rows to a CSV file, writing the header first if the file is new; each row is flushed to disk."""

    def __init__(self, path: Path, columns: list[str]) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        new = not self.path.exists() or self.path.stat().st_size == 0
        self._fh = open(self.path, "a", encoding="utf-8", newline="")
        if new:
            self._write_line(self.columns)

    def _write_line(self, cells: Iterable[str]) -> None:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(list(cells))
        self._fh.write(buf.getvalue())  # one write per line: a crash leaves at most a cut last line
        self._fh.flush()
        os.fsync(self._fh.fileno())

    def write(self, row: dict[str, Any]) -> None:
        """Append one row (missing columns are left empty)."""
        self._write_line(format_value(row[c]) if c in row else "" for c in self.columns)

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> "RowWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def same_rows(a: dict[str, Any], b: dict[str, Any], ignore: Iterable[str] = ("seconds",)) -> bool:
    """Whether two rows agree in every column but ``ignore`` (NaN equals NaN)."""
    skip = set(ignore)
    if set(a) - skip != set(b) - skip:
        return False
    for k in a:
        if k in skip:
            continue
        x, y = a[k], b[k]
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
            continue
        if x != y:
            return False
    return True
