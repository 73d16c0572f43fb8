"""CSV tables of operating points for ``tireopt tire eval`` (SI units, header row)."""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from cli.errors import fail


def read_columns(
    path: Path, required: Sequence[str], optional: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    """Read numeric columns by header name; errors name the file, line and column."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        fail(f"{path}: cannot read ({exc.strerror})")
    if not rows:
        fail(f"{path}: empty file (a header row {','.join(required)} is needed)")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        fail(f"{path}:1: missing column {missing[0]!r} (header has {','.join(header)})")
    wanted = [c for c in (*required, *optional) if c in header]
    index = {c: header.index(c) for c in wanted}
    data: dict[str, list[float]] = {c: [] for c in wanted}
    for line_no, row in enumerate(rows[1:], start=2):
        if not row or all(not cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            fail(f"{path}:{line_no}: {len(row)} fields, the header has {len(header)}")
        for c, i in index.items():
            text = row[i].strip()
            try:
                value = float(text)
            except ValueError:
                fail(f"{path}:{line_no}: column {c!r}: {text!r} is not a number")
            if not math.isfinite(value):
                fail(f"{path}:{line_no}: column {c!r}: {text!r} is not finite")
            data[c].append(value)
    if not data[required[0]]:
        fail(f"{path}: no data rows")
    return {c: np.array(v) for c, v in data.items()}


def write_columns(path: Path, columns: Mapping[str, np.ndarray]) -> None:
    """Write equal-length columns with full float precision (``repr``)."""
    names = list(columns)
    n = len(next(iter(columns.values())))
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow([repr(float(columns[c][i])) for c in names])
