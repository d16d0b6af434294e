"""The one memo (acs.memo): bounded, owner-scoped, cleared on demand; and no other cache in acs/.

The scan below reads every module of ``acs/`` (AST, no import) and reports what would be a
hidden cache: a module-level ``dict``/``list``/``set``/``OrderedDict``/... that is empty
(it exists only to be filled) or that a function of the module mutates, an
``lru_cache``/``functools.cache`` decorator, or a write into some object's ``__dict__``.
Constant tables (filled once in their literal, never mutated) are not caches and pass.
"""

from __future__ import annotations

import ast
import gc
from pathlib import Path

import pytest

import acs
from acs import memo
from acs.memo import Memo, memoised

ROOT = Path(acs.__file__).parent

CONTAINERS = {
    "dict", "list", "set", "OrderedDict", "defaultdict", "deque", "Counter", "bytearray",
    "WeakKeyDictionary", "WeakValueDictionary", "WeakSet",
}  # fmt: skip
MUTATORS = {
    "append", "extend", "insert", "pop", "popitem", "remove", "clear", "update", "setdefault",
    "add", "discard", "appendleft", "move_to_end", "sort", "reverse",
}  # fmt: skip
CACHE_DECORATORS = {"lru_cache", "cache"}

#: the memo module itself keeps the registry of memos (the one place allowed)
ALLOWED_FILES = {"memo.py"}


def _is_container(node: ast.expr) -> bool:
    if isinstance(node, ast.Dict | ast.List | ast.Set | ast.DictComp | ast.ListComp | ast.SetComp):
        return True
    if isinstance(node, ast.Call):
        f = node.func
        name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
        return name in CONTAINERS
    return False


def _is_empty(node: ast.expr) -> bool:
    if isinstance(node, ast.Dict):
        return not node.keys
    if isinstance(node, ast.List | ast.Set):
        return not node.elts
    return isinstance(node, ast.Call) and not node.args and not node.keywords


def _module_containers(tree: ast.Module) -> dict[str, tuple[int, bool]]:
    """``{name: (line, empty)}`` of the module-level mutable containers."""
    out = {}
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        if not _is_container(value):
            continue
        for t in targets:
            if isinstance(t, ast.Name) and t.id != "__all__":
                out[t.id] = (node.lineno, _is_empty(value))
    return out


def _local_names(fn: ast.AST) -> set[str]:
    """Names a function binds itself (parameters, assignments): they shadow module names."""
    names = set()
    if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
        a = fn.args
        names |= {x.arg for x in a.posonlyargs + a.args + a.kwonlyargs}
        names |= {x.arg for x in (a.vararg, a.kwarg) if x is not None}
    for node in ast.walk(fn):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
    return names


def _mutated(tree: ast.Module, names: set[str]) -> dict[str, int]:
    """Module-level container names that a function of the module mutates (first line)."""
    out: dict[str, int] = {}
    for fn in ast.walk(tree):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            continue
        visible = names - _local_names(fn)
        for node in ast.walk(fn):
            base = None
            if isinstance(node, ast.Subscript) and isinstance(node.ctx, ast.Store | ast.Del):
                base = node.value
            elif isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
                if node.func.attr in MUTATORS:
                    base = node.func.value
            elif isinstance(node, ast.AugAssign):
                base = node.target
            if isinstance(base, ast.Name) and base.id in visible:
                out.setdefault(base.id, node.lineno)
    return out


def hidden_caches(source: str, where: str) -> list[str]:
    """Everything in ``source`` that keeps state between calls outside :mod:`acs.memo`."""
    tree = ast.parse(source)
    found = []
    containers = _module_containers(tree)
    mutated = _mutated(tree, set(containers))
    for name, (line, empty) in containers.items():
        if name in mutated:
            found.append(f"{where}:{line}: {name} is mutated (line {mutated[name]})")
        elif empty:
            found.append(f"{where}:{line}: {name} is an empty module-level container")
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
            for d in node.decorator_list:
                d = d.func if isinstance(d, ast.Call) else d
                name = d.attr if isinstance(d, ast.Attribute) else getattr(d, "id", "")
                if name in CACHE_DECORATORS:
                    found.append(f"{where}:{node.lineno}: @{name} on {node.name}")
        if isinstance(node, ast.Attribute) and node.attr == "__dict__":
            parent_write = False
            for p in ast.walk(tree):
                if (
                    isinstance(p, ast.Subscript)
                    and p.value is node
                    and isinstance(p.ctx, ast.Store | ast.Del)
                ) or (
                    isinstance(p, ast.Call)
                    and isinstance(p.func, ast.Attribute)
                    and p.func.value is node
                    and p.func.attr in MUTATORS
                ):
                    parent_write = True
            if parent_write:
                found.append(f"{where}:{node.lineno}: writes into {ast.unparse(node)}")
    return found


def test_no_hidden_cache_in_acs() -> None:
    found = []
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT)
        if str(rel) in ALLOWED_FILES:
            continue
        found += hidden_caches(path.read_text(encoding="utf-8"), f"acs/{rel}")
    assert not found, "caches outside acs.memo:\n" + "\n".join(found)


@pytest.mark.parametrize(
    "source",
    [
        "_C = {}\ndef f(k):\n    return _C.get(k)\n",  # an empty table, to be filled
        "_C = {'a': 1}\ndef f(k, v):\n    _C[k] = v\n",  # a table mutated later
        "_C: list[int] = [1]\ndef f():\n    _C.append(2)\n",
        "from collections import OrderedDict\n_C = OrderedDict()\n",
        "import functools\n@functools.lru_cache(maxsize=4)\ndef f(x):\n    return x\n",
        "from functools import cache\n@cache\ndef f(x):\n    return x\n",
        "def f(obj):\n    obj.__dict__.setdefault('_c', {})\n",
        "def f(obj):\n    obj.__dict__['_c'] = 1\n",
    ],
)
def test_the_scan_finds_each_kind_of_cache(source: str) -> None:
    assert hidden_caches(source, "x.py")


def test_the_scan_passes_constant_tables_and_local_state() -> None:
    src = (
        "UNITS = {'a': 'dB'}\nHEAD = ['x', 'y']\n"
        "def f(k):\n    c = {}\n    c[k] = UNITS[k]\n    return c\n"
        "def g(UNITS):\n    UNITS['b'] = 1\n"  # a parameter shadows the module name
    )
    assert hidden_caches(src, "x.py") == []


class _Owner:
    """A weakly referenceable stand-in for a plant or spacecraft object."""


def test_memo_is_bounded_lru_and_counts() -> None:
    m: Memo[int] = Memo("test.lru", maxsize=2)
    made = []

    def make(v: int):  # noqa: ANN202
        return lambda: made.append(v) or v

    assert m.get("a", make(1)) == 1
    assert m.get("b", make(2)) == 2
    assert m.get("a", make(99)) == 1  # hit: not remade
    assert m.get("c", make(3)) == 3  # evicts "b", the least recently used
    assert m.get("b", make(4)) == 4  # remade
    assert made == [1, 2, 3, 4]
    assert len(m) == 2 and (m.info.hits, m.info.misses) == (1, 4)
    m.clear()
    assert len(m) == 0 and m.info.hits == 0
    with pytest.raises(ValueError, match="maxsize"):
        Memo("test.bad", maxsize=0)


def test_owner_scoped_entries_follow_identity_and_die_with_the_owner() -> None:
    m: Memo[str] = Memo("test.owner", maxsize=8)
    a, b = _Owner(), _Owner()
    assert m.get("k", lambda: "of a", owner=a) == "of a"
    assert m.get("k", lambda: "of b", owner=b) == "of b"  # same key, other owner: other entry
    assert m.get("k", lambda: "again", owner=a) == "of a"
    assert len(m) == 2
    del a
    gc.collect()
    assert len(m) == 1  # a's entry went with a (weak reference), b's stays
    assert m.get("k", lambda: "again", owner=b) == "of b"


def test_keep_false_is_returned_but_not_stored() -> None:
    m: Memo[tuple[str, bool]] = Memo("test.keep", maxsize=4)
    assert m.get("k", lambda: ("vm", False), keep=lambda v: v[1]) == ("vm", False)
    assert len(m) == 0
    assert m.get("k", lambda: ("c", True), keep=lambda v: v[1]) == ("c", True)
    assert m.get("k", lambda: ("other", True)) == ("c", True)


def test_memoised_is_content_keyed_and_clear_empties_every_memo() -> None:
    calls = []

    @memoised("test.memoised", maxsize=4)
    def f(x: float, *, scale: float = 1.0) -> float:
        calls.append(x)
        return x * scale

    assert f(1.5) == f(1.5) == 1.5
    assert f(1.5, scale=2.0) == 3.0
    assert calls == [1.5, 1.5]
    assert f.memo in memo.memos()  # type: ignore[attr-defined]
    memo.clear()
    assert len(f.memo) == 0  # type: ignore[attr-defined]
    f(1.5)
    assert calls == [1.5, 1.5, 1.5]
    f.cache_clear()  # type: ignore[attr-defined]  # the lru_cache spelling
    assert len(f.memo) == 0  # type: ignore[attr-defined]


def test_the_simulation_memos_are_declared_in_acs_memo() -> None:
    import acs.cli.campaign
    import acs.model.linearise
    import acs.sim.integrator
    import acs.verify.dynamics
    import acs.verify.fused
    import acs.verify.postprocess
    import acs.verify.simulator  # noqa: F401

    names = {m.name for m in memo.memos()}
    assert {
        "sim.compiled_intervals",
        "verify.plants",
        "verify.input_jacobians",
        "verify.fused_chunks",
        "verify.rowwise_blocks",
        "model.charts",
        "cli.campaign_evaluators",
    } <= names
