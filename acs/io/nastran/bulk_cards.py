"""Nastran bulk data cards: small, large and free field; continuations; INCLUDE; short reals.

A card is a name and its data fields; field 10 of each line (continuation id) is dropped,
so data field ``k`` (Nastran field ``k + 2`` of the first line, counting the name as
field 1) is ``fields[k]`` and a continuation line adds 8 more. Large-field lines
(``GRID*``) hold 4 data fields of 16 columns, so two of them make one small-field line.
Free-field lines split on commas into the same 10-field pattern.

Reals may be written without ``E``: ``2.5900-3`` = 2.59e-3, ``-1.2+4`` = -1.2e4; also ``.5``
and ``2000.`` (guide §7).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from acs.errors import DataFileError
from acs.io.nastran._lines import error, read_lines

_NUMBER = re.compile(r"([+-]?(?:\d+\.\d*|\.\d+|\d+))(?:[EeDd]([+-]?\d+)|([+-]\d+))?")
_INTEGER = re.compile(r"[+-]?\d+")
_INCLUDE = re.compile(r"^\s*INCLUDE\b", re.IGNORECASE)
#: Deepest INCLUDE nesting followed before the deck is declared circular.
_MAX_INCLUDE_DEPTH = 20


def nastran_real(text: str) -> float:
    """Parse a Nastran real (``2.5900-3``, ``-1.2+4``, ``.5``, ``1.0E+3``, ``1.D0``, ``7``).

    Raises ``ValueError`` if ``text`` is not a finite number.
    """
    s = text.strip()
    m = _NUMBER.fullmatch(s)
    if m is None:
        raise ValueError(f"not a Nastran number: {text!r}")
    mantissa, exp_e, exp_bare = m.groups()
    exp = exp_e if exp_e is not None else exp_bare
    value = float(mantissa + ("e" + exp if exp is not None else ""))
    if value != value or value in (float("inf"), float("-inf")):
        raise ValueError(f"not a finite number: {text!r}")
    return value


@dataclass(frozen=True)
class Card:
    """One bulk data entry.

    Attributes
    ----------
    name : upper-case card name without the large-field ``*`` (``GRID``).
    fields : data fields (stripped text, ``""`` = blank), field 10s removed.
    source : file name; line : 1-based line of the first physical line.
    lines : 1-based line of each group of 8 data fields.
    """

    name: str
    fields: tuple[str, ...]
    source: str
    line: int
    lines: tuple[int, ...]

    def where(self, k: int | None = None) -> str:
        line = self.line if k is None else self.lines[min(k // 8, len(self.lines) - 1)]
        return f"{self.source}:{line}"

    def fail(self, k: int | None, message: str) -> DataFileError:
        return DataFileError(f"{self.name} card: {message}", where=self.where(k))

    def text(self, k: int) -> str:
        return self.fields[k] if k < len(self.fields) else ""

    def integer(self, k: int, label: str, default: int | None = None) -> int:
        """Data field ``k`` (0-based) as an integer; blank gives ``default``."""
        s = self.text(k)
        if not s:
            if default is None:
                raise self.fail(k, f"field {label} is blank, an integer is required")
            return default
        if not _INTEGER.fullmatch(s):
            raise self.fail(k, f"field {label} must be an integer, got {s!r}")
        if len(s) > 11 or abs(int(s)) > 2**31 - 1:
            raise self.fail(k, f"field {label} = {s[:24]!r} exceeds the 32-bit integer range")
        return int(s)

    def real(self, k: int, label: str, default: float | None = None) -> float:
        """Data field ``k`` (0-based) as a real; blank gives ``default``."""
        s = self.text(k)
        if not s:
            if default is None:
                raise self.fail(k, f"field {label} is blank, a real number is required")
            return default
        try:
            return nastran_real(s)
        except ValueError:
            raise self.fail(k, f"field {label} must be a real number, got {s!r}") from None


def _line_fields(raw: str, source: str, line: int) -> tuple[str, list[str], bool]:
    """(first field, data fields, large) of one physical line."""
    if "," in raw:
        parts = raw.split(",")
        head = parts[0].strip()
        large = head.endswith("*") or head == "*"
        width = 4 if large else 8
        data = [p.strip() for p in parts[1 : 1 + width]]
        rest = [p.strip() for p in parts[1 + width :]]
        if len(rest) > 1:
            raise error(
                source, line, f"free-field line has more than {width} data fields: {raw.strip()!r}"
            )
        return head, data + [""] * (width - len(data)), large
    head = raw[:8].strip()
    if head.endswith("*") or head == "*":
        return head, [raw[8 + 16 * k : 24 + 16 * k].strip() for k in range(4)], True
    return head, [raw[8 + 8 * k : 16 + 8 * k].strip() for k in range(8)], False


def cards_from_lines(lines: list[tuple[str, str, int]]) -> list[Card]:
    """Assemble cards from ``(text, source, line)`` bulk data lines (comments allowed)."""
    cards: list[Card] = []
    name = ""
    fields: list[str] = []
    line_nos: list[int] = []
    first: tuple[str, int] = ("", 0)
    pending_large = 0

    def flush() -> None:
        if name:
            cards.append(Card(name, tuple(fields), first[0], first[1], tuple(line_nos)))

    for raw, source, line in lines:
        text = raw.split("$", 1)[0].expandtabs(8).rstrip()
        if not text.strip():
            continue
        head, data, large = _line_fields(text, source, line)
        is_cont = not head or head.startswith(("+", "*"))
        if is_cont:
            if not name:
                raise error(source, line, f"continuation line without a card: {raw.strip()!r}")
            if not large or pending_large % 2 == 0:
                line_nos.append(line)
            pending_large = pending_large + 1 if large else 0
            fields.extend(data)
            continue
        flush()
        name = head.rstrip("*").upper()
        if not name.replace("_", "").isalnum():
            raise error(source, line, f"not a bulk data card name: {head!r}")
        fields = list(data)
        line_nos = [line]
        first = (source, line)
        pending_large = 1 if large else 0
    flush()
    return [c if c.fields[-1:] != ("",) else _trimmed(c) for c in cards]


def _trimmed(card: Card) -> Card:
    fields = list(card.fields)
    while fields and not fields[-1]:
        fields.pop()
    return Card(card.name, tuple(fields), card.source, card.line, card.lines)


def deck_lines(path: Path) -> list[tuple[str, str, int]]:
    """Bulk data lines of a deck, INCLUDEs expanded (relative to the including file).

    Lines before ``BEGIN BULK`` are dropped if the deck has one; reading stops at
    ``ENDDATA`` and at ``BEGIN SUPER``/``BEGIN BULK AUXMODEL`` sections.
    """
    lines = _expand(Path(path), depth=0, stack=())
    begin = next(
        (k for k, (text, _, _) in enumerate(lines) if _is_begin_bulk(text)),
        None,
    )
    body = lines if begin is None else lines[begin + 1 :]
    out = []
    for entry in body:
        head = " ".join(entry[0].split("$", 1)[0].upper().split())
        if head.startswith("ENDDATA") or (head.startswith("BEGIN") and head != "BEGIN BULK"):
            break
        out.append(entry)
    return out


def _is_begin_bulk(text: str) -> bool:
    return text.split("$", 1)[0].upper().split() == ["BEGIN", "BULK"]


def _expand(path: Path, *, depth: int, stack: tuple[Path, ...]) -> list[tuple[str, str, int]]:
    resolved = path.resolve()
    if resolved in stack or depth > _MAX_INCLUDE_DEPTH:
        raise DataFileError("INCLUDE loop: the file includes itself", where=str(path))
    raw = read_lines(path)
    source = str(path)
    out: list[tuple[str, str, int]] = []
    k = 0
    while k < len(raw):
        text = raw[k]
        if _INCLUDE.match(text) and not text.lstrip().startswith("$"):
            start = k
            joined = text.split("$", 1)[0].strip()
            while joined.count("'") + joined.count('"') == 1 and k + 1 < len(raw):
                k += 1
                joined += raw[k].split("$", 1)[0].strip()
            m = re.match(r"^\s*INCLUDE\s*(['\"])(.+?)\1\s*$", joined, re.IGNORECASE)
            if m is None:
                raise error(source, start + 1, f"malformed INCLUDE statement: {joined!r}")
            target = path.parent / m.group(2).strip()
            if not target.is_file():
                raise error(source, start + 1, f"INCLUDE file not found: {target}")
            out.extend(_expand(target, depth=depth + 1, stack=stack + (resolved,)))
        else:
            out.append((text, source, k + 1))
        k += 1
    return out
