"""A MoorDyn v2 input file read before MoorDyn reads it: the checks that MoorDyn would not make
(it reads a malformed file into a wrong model rather than report an error), and the number of
its lines. The sections and their header rows as MoorDyn 2.7's reader finds them."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import MoorDynError

# MoorDyn 2.7.2 crashes (segfault, abort or endless loop) on some malformed files instead of
# returning an error code; these cases are caught here. Section names as MoorDyn's ReadInFile
# looks for them (substring of the upper-cased header), and how many lines after the header its
# table starts.
_SECTIONS: tuple[tuple[tuple[str, ...], int], ...] = (
    (("OPTIONS",), 1),
    (("LINE DICTIONARY", "LINE TYPES"), 3),
    (("ROD DICTIONARY", "ROD TYPES"), 3),
    (("BODIES", "BODY LIST", "BODY PROPERTIES"), 3),
    (("POINTS", "POINT LIST", "POINT PROPERTIES", "CONNECTION PROPERTIES", "NODE PROPERTIES"), 3),
    (("RODS", "ROD LIST", "ROD PROPERTIES"), 3),
    (("LINES", "LINE LIST", "LINE PROPERTIES"), 3),
    (("FAILURE",), 3),
    (("OUTPUT",), 1),
)


def _atoi(text: str) -> int:
    m = re.match(r"\s*([+-]?\d+)", text)
    return int(m.group(1)) if m else 0


def _atof(text: str) -> float:
    m = re.match(r"\s*([+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?|[+-]?(inf|nan))", text, re.I)
    return float(m.group(1)) if m else 0.0


def _sections(lines: list[str]):
    """(name, header index, first row index, end index or None if not closed) of each section
    MoorDyn's reader finds in the file's ``lines`` (:data:`_SECTIONS`)."""
    for names, skip in _SECTIONS:
        header = next((i for i, text in enumerate(lines)
                       if "---" in text and any(n in text.upper() for n in names)), None)
        if header is None:
            continue
        start = header + skip
        end = next((j for j in range(start, len(lines)) if "---" in lines[j]), None)
        yield names[0], header, start, end


def line_count(coupling) -> int:
    """Number of MoorDyn lines of a model's ``moordyn`` (``model.MoorDynCoupling``): its line
    names, or the rows of its input's LINES table (as :func:`check_moordyn_input` counts them;
    MoorDyn's own count is checked against it when the compiled engine attaches to it)."""
    if coupling.line_names is not None:
        return len(coupling.line_names)
    lines = [line.rstrip() for line in coupling.input_text.split("\n")]
    for name, _, start, end in _sections(lines):
        if name == "LINES":
            return sum(1 for text in lines[start:end if end is not None else len(lines)]
                       if len(text.split()) >= 7)
    return 0


def check_moordyn_input(path) -> Path:
    """Check a MoorDyn input file for the defects that make MoorDyn 2.7.2 crash or hang
    rather than report an error; returns the resolved path, raises :class:`MoorDynError`.

    Checked: the file exists and is readable; every section is closed by a dashed line (MoorDyn
    reads past the end of the file otherwise); lines have at least one segment; ``dtM``,
    ``CFL`` and ``dtIC`` are positive; output channels refer to existing lines. Anything else
    is left to MoorDyn's own parser, whose messages :class:`MoorDynSystem` reports.
    """
    p = Path(path)
    if not p.exists():
        raise MoorDynError(f"MoorDyn input file not found: {p}")
    if not p.is_file():
        raise MoorDynError(f"MoorDyn input file is not a file: {p}")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise MoorDynError(f"cannot read MoorDyn input file {p}: {exc}") from None
    lines = [line.rstrip() for line in raw.decode("latin-1").split("\n")]

    def fail(message: str, index: int | None = None) -> MoorDynError:
        where = f"{p}" + (f", line {index + 1}" if index is not None else "")
        return MoorDynError(f"invalid MoorDyn input file {where}: {message}")

    rows: dict[str, list[tuple[int, str]]] = {}
    for name, header, start, end in _sections(lines):
        if end is None:
            raise fail(f"section '{name}' (line {header + 1}) is not closed by a dashed "
                       f"line ('-----'); MoorDyn needs one after the last section", header)
        rows[name] = [(j, lines[j]) for j in range(start, end)]

    n_lines = 0
    for j, text in rows.get("LINES", []):
        entries = text.split()
        if len(entries) < 7:
            continue  # MoorDyn reports it
        n_lines += 1
        if _atoi(entries[5]) < 1:
            raise fail(f"line {entries[0]!r} has NumSegs = {entries[5]!r}; at least 1 "
                       f"segment is required", j)
    for j, text in rows.get("OPTIONS", []):
        entries = text.split()
        if len(entries) < 2:
            continue
        name = entries[1].lower()
        if name in ("dtm", "cfl", "dtic", "icdt"):
            value = _atof(entries[0])
            if not value > 0.0 or not np.isfinite(value):
                raise fail(f"option {entries[1]} = {entries[0]!r} must be a positive number", j)
    for j, text in rows.get("OUTPUT", []):
        for token in text.split():
            m = re.match(r"(FAIRTEN|ANCHTEN|LINE|L)(\d+)", token.upper())
            if m and not 1 <= int(m.group(2)) <= n_lines:
                raise fail(f"output channel {token!r} refers to line {m.group(2)}, but there "
                           f"are {n_lines} lines", j)
    return p
