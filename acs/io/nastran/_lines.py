"""Text input shared by the Nastran readers: bytes to lines, locations, printed numbers.

Nastran text files are read as bytes and decoded as latin-1, which never fails: the MSC
banners carry cp1252 bytes (0x95, 0x96) that strict UTF-8 rejects. Lines are split on LF,
CRLF or a lone CR only (``str.splitlines`` would also split on the latin-1 byte 0x85).
Line numbers in messages are 1-based, as an editor shows them.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from acs.errors import DataFileError

#: A printed f06/punch number: ``8.232777E+06``, ``0.0``, ``-6.8D-05``, or the Fortran form
#: without the ``E`` for three-digit exponents (``1.000000+100``).
_PRINTED = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+))(?:[EeDd]([+-]?\d+)|([+-]\d{3}))?")


def read_lines(path: Path) -> list[str]:
    """Read ``path`` as bytes, decode latin-1 and split into lines (no line ends)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise DataFileError("file not found", where=str(path)) from None
    except IsADirectoryError:
        raise DataFileError("is a directory, not a file", where=str(path)) from None
    except OSError as exc:
        raise DataFileError(
            f"cannot read the file ({exc.strerror or exc})", where=str(path)
        ) from None
    return split_lines(data.decode("latin-1"))


def split_lines(text: str) -> list[str]:
    """Split on CRLF, LF or CR; a final line end does not add an empty line."""
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def where(source: str, line: int) -> str:
    """``source:line`` with a 1-based line number."""
    return f"{source}:{line}"


def error(source: str, line: int, message: str) -> DataFileError:
    """A :class:`DataFileError` located at ``source:line`` (1-based)."""
    return DataFileError(message, where=where(source, line))


def printed_float(token: str) -> float:
    """Parse one printed number; raise ``ValueError`` unless it is a finite number."""
    try:
        value = float(token)
    except ValueError:
        m = _PRINTED.fullmatch(token)
        if m is None:
            raise
        exp = m.group(2) if m.group(2) is not None else m.group(3)
        value = float(m.group(1) + ("e" + exp if exp is not None else ""))
    else:
        if "_" in token:
            raise ValueError(f"not a printed number: {token!r}")
    if not math.isfinite(value):
        raise ValueError(f"not a finite number: {token!r}")
    return value


def printed_floats(tokens: list[str]) -> list[float]:
    """:func:`printed_float` for each token."""
    return [printed_float(t) for t in tokens]


#: Nastran integers (grid, point, mode ids) are 32-bit: anything longer is not an id.
MAX_ID = 2**31 - 1


def is_int_token(token: str) -> bool:
    """True for an unsigned decimal integer (ASCII digits only) that fits a Nastran id."""
    return token.isascii() and token.isdecimal() and len(token) <= 10 and int(token) <= MAX_ID
