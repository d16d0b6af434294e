"""Docstrings in ``acs/`` say what their function or class does.

A docstring that is only a pointer to the module docstring ("(module docstring)" as the
description, or exactly "See the module docstring.") tells the reader nothing at the
point of use: this test finds them by parsing every module (no import) and fails on each
one not in the allowlist. A pointer as an extra sentence after a real summary is fine
("... ; the module docstring derives it").
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "acs"

# (path relative to acs/, qualified name): placeholders still to write (none left; a new
# entry needs the comment "still to write")
ALLOWLIST: set[tuple[str, str]] = set()

_POINTER = re.compile(r"^\s*see the module docstring\.?\s*$", re.IGNORECASE)


def _docstrings(path: Path) -> list[tuple[str, str]]:
    """``(qualified name, docstring)`` of every class and function in ``path``."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out: list[tuple[str, str]] = []

    def walk(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                name = f"{prefix}{child.name}"
                doc = ast.get_docstring(child)
                if doc is not None:
                    out.append((name, doc))
                walk(child, name + ".")

    walk(tree, "")
    return out


def is_placeholder(doc: str) -> bool:
    """True when ``doc`` refers to the module docstring instead of describing."""
    return "(module docstring)" in doc or bool(_POINTER.match(doc))


def _placeholders() -> set[tuple[str, str]]:
    found = set()
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        for name, doc in _docstrings(path):
            if is_placeholder(doc):
                found.add((rel, name))
    return found


def test_detector_recognises_placeholders() -> None:
    assert is_placeholder("Read a design file (module docstring).")
    assert is_placeholder("See the module docstring.")
    assert is_placeholder("  see the module docstring  ")
    assert not is_placeholder("Read a design file; the module docstring gives the format.")
    assert not is_placeholder("The gain.\n\nSee the module docstring for the derivation.")


def test_no_docstring_is_only_a_pointer_to_the_module_docstring() -> None:
    found = _placeholders()
    new = sorted(found - ALLOWLIST)
    assert not new, "docstrings that only point at the module docstring:\n" + "\n".join(
        f"  acs/{p}: {n}" for p, n in new
    )


def test_allowlist_has_no_stale_entries() -> None:
    # an entry whose docstring was written must leave the allowlist
    stale = sorted(ALLOWLIST - _placeholders())
    assert not stale, f"allowlisted but no longer placeholders: {stale}"
