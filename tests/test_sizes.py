"""Modules stay under 600 lines and functions under 80 lines of code (issue 11, point 5).

A function's length is counted from its ``def`` line to its last line, minus its docstring
(the numpydoc sections the house style asks for are documentation, not a second job). An
exception needs an entry in :data:`ALLOWED` with the reason, and an entry that is no longer
needed fails the test, so the list only shrinks.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1] / "acs"
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80

#: ``"acs/<path>.py::<function>"`` -> why it may stay longer
ALLOWED: dict[str, str] = {}


def code_lines(fn: ast.FunctionDef | ast.AsyncFunctionDef) -> int:
    """Lines of ``fn`` without its docstring."""
    n = fn.end_lineno - fn.lineno + 1  # type: ignore[operator]
    first = fn.body[0] if fn.body else None
    if (
        isinstance(first, ast.Expr)
        and isinstance(first.value, ast.Constant)
        and isinstance(first.value.value, str)
    ):
        n -= first.end_lineno - first.lineno + 1  # type: ignore[operator]
    return n


def long_functions(source: str, where: str) -> dict[str, int]:
    out = {}
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            n = code_lines(node)
            if n > MAX_FUNCTION_LINES:
                out[f"{where}::{node.name}"] = n
    return out


def test_no_module_over_600_lines() -> None:
    big = {
        str(p.relative_to(ROOT.parent)): n
        for p in sorted(ROOT.rglob("*.py"))
        if (n := len(p.read_text(encoding="utf-8").splitlines())) > MAX_MODULE_LINES
    }
    assert not big, f"modules over {MAX_MODULE_LINES} lines: {big}"


def test_no_function_over_80_lines_of_code() -> None:
    found: dict[str, int] = {}
    for p in sorted(ROOT.rglob("*.py")):
        found |= long_functions(p.read_text(encoding="utf-8"), str(p.relative_to(ROOT.parent)))
    unexplained = {k: v for k, v in found.items() if k not in ALLOWED}
    assert not unexplained, f"functions over {MAX_FUNCTION_LINES} lines of code: {unexplained}"
    stale = sorted(set(ALLOWED) - set(found))
    assert not stale, f"no longer over the limit, remove from ALLOWED: {stale}"


def test_the_counter_sees_a_long_function_and_skips_the_docstring() -> None:
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    doc = '    """' + "\n".join(["doc"] * 30) + '"""\n'
    src = f"def f():\n{doc}{body}\n"  # 1 + 80 code lines, 30 docstring lines
    assert long_functions(src, "m.py") == {"m.py::f": MAX_FUNCTION_LINES + 1}
    src_short = f"def f():\n{doc}" + "\n".join(body.splitlines()[1:]) + "\n"
    assert long_functions(src_short, "m.py") == {}
