"""Issue 11 point 6: only ``acs.io`` (and the CLI through it) writes files.

An AST scan of every module of ``acs`` outside ``acs/io`` for the calls that create or
replace files: ``open(..., "w"/"a"/"x"/"+")``, ``Path.write_text``/``write_bytes``/
``Path.open("w")``, numpy's ``save``/``savez``/``savez_compressed``/``savetxt``,
``to_csv``, ``savemat``, ``savefig``, ``os.replace``/``os.rename``, ``shutil.copy*``/
``shutil.move``, ``tempfile.mkstemp``/``NamedTemporaryFile``. Each module that still does
is listed in :data:`EXCEPTIONS` with the reason; a new writer outside ``acs/io`` fails the
test, and so does a stale entry (an exception that no longer writes).
"""

from __future__ import annotations

import ast
from pathlib import Path

ACS = Path(__file__).resolve().parents[2] / "acs"

#: module (relative to acs/) -> why it writes files itself.
EXCEPTIONS = {
    # A cache, not an output: compiled right-hand sides under ACS_CACHE_DIR, written by
    # rename so concurrent readers only ever see complete files; it is never a user's file.
    "sim/compile.py": "compile cache (ACS_CACHE_DIR)",
    # The software-in-the-loop build: generated C written into a private build folder
    # (a cache keyed by the code's hash) and compiled there; not a user output.
    "export/sil.py": "SIL build folder (cache)",
    # Writes the OSQP-generated C next to its own C files into the folder the caller gives
    # (acs.io.export_file, which checks and fills it atomically, or the SIL build folder).
    "export/mpc_code.py": "generated MPC C sources into the caller's folder",
    # The report package renders pages and figures (matplotlib's savefig needs a path) into
    # an acs.io.atomic.ResultSet (all files at once or none).
    "report/__init__.py": "report pages and figures into an acs.io.atomic.ResultSet",
    "report/compare.py": "comparison page and figures into an acs.io.atomic.ResultSet",
    "report/pdf.py": "PDF report via matplotlib's PdfPages (path from acs.io.atomic)",
}

_NUMPY = {"save", "savez", "savez_compressed", "savetxt"}
_METHODS = {"write_text", "write_bytes", "to_csv", "savemat", "savefig", "mkstemp"}
_QUALIFIED = {
    ("os", "replace"), ("os", "rename"), ("shutil", "move"), ("shutil", "copy"),
    ("shutil", "copy2"), ("shutil", "copyfile"), ("tempfile", "NamedTemporaryFile"),
}  # fmt: skip


def _write_mode(call: ast.Call, pos: int) -> bool:
    mode = call.args[pos] if len(call.args) > pos else None
    for kw in call.keywords:
        if kw.arg == "mode":
            mode = kw.value
    if mode is None:
        return False
    if not isinstance(mode, ast.Constant):
        return True  # a computed mode: count it (list it if it is legitimate)
    return any(c in str(mode.value) for c in "wax+")


def writes(tree: ast.AST) -> list[str]:
    """The file-writing calls in a module's AST, as ``line: call``."""
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
        owner = f.value.id if isinstance(f, ast.Attribute) and isinstance(f.value, ast.Name) else ""
        if (owner, name) == ("os", "open"):  # low-level: flags; os.devnull is no file
            hit = ast.unparse(node.args[0]) != "os.devnull" and any(
                flag in ast.unparse(node) for flag in ("O_WRONLY", "O_RDWR", "O_CREAT")
            )
        else:
            hit = (isinstance(f, ast.Name) and name == "open" and _write_mode(node, 1)) or (
                isinstance(f, ast.Attribute) and name == "open" and _write_mode(node, 0)
            )
        hit = (
            hit
            or (owner in ("np", "numpy") and name in _NUMPY)
            or (isinstance(f, ast.Attribute) and name in _METHODS)
            or (owner, name) in _QUALIFIED
        )
        if hit:
            found.append(f"{node.lineno}: {ast.unparse(node.func)}")
    return found


def _offenders() -> dict[str, list[str]]:
    out = {}
    for path in sorted(ACS.rglob("*.py")):
        rel = path.relative_to(ACS).as_posix()
        if rel.startswith("io/"):
            continue
        hits = writes(ast.parse(path.read_text(encoding="utf-8")))
        if hits:
            out[rel] = hits
    return out


def test_only_io_writes_files():
    offenders = _offenders()
    new = {k: v for k, v in offenders.items() if k not in EXCEPTIONS}
    assert not new, f"file writes outside acs/io (route them through acs.io): {new}"
    stale = sorted(set(EXCEPTIONS) - set(offenders))
    assert not stale, f"listed exceptions that no longer write files (remove them): {stale}"


def test_the_scan_sees_each_kind_of_write():
    # the detector itself: every form is found, reads are not
    src = """
open(p, "w"); open(p, mode="ab"); open(p); open(p, "r"); p.open("w"); p.open()
os.open(p, os.O_WRONLY | os.O_CREAT); os.open(os.devnull, os.O_WRONLY); os.open(p, os.O_RDONLY)
p.write_text("x"); p.write_bytes(b""); np.savez(p); np.savetxt(p, a); numpy.save(p, a)
df.to_csv(p); scipy.io.savemat(p, {}); fig.savefig(p); os.replace(a, b); shutil.move(a, b)
tempfile.mkstemp(); tempfile.NamedTemporaryFile(); np.load(p); p.read_text()
"""
    got = [w.split(": ", 1)[1] for w in writes(ast.parse(src))]
    assert sorted(got) == sorted([
        "open", "open", "p.open", "os.open", "p.write_text", "p.write_bytes", "np.savez",
        "np.savetxt", "numpy.save", "df.to_csv", "scipy.io.savemat", "fig.savefig", "os.replace",
        "shutil.move", "tempfile.mkstemp", "tempfile.NamedTemporaryFile",
    ])  # fmt: skip


def test_cli_linearise_and_simulate_write_through_io():
    for rel in ("cli/linearise.py", "cli/simulate.py"):
        assert not writes(ast.parse((ACS / rel).read_text(encoding="utf-8"))), rel
