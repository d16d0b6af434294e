"""Export files: JSON against its schema, .mat through loadmat, the constants header in C."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from acs.errors import AcsInputError
from acs.export.c_literals import c_double
from acs.export.sil import CFLAGS, find_compiler
from acs.io.export_file import (
    export_contents,
    header_text,
    json_text,
    mat_bytes,
    read_json,
    schema,
    write_files,
)
from acs.io.json_schema import validate
from tests.export.conftest import BUNDLED, bundled

# The variable names docs/flight-code.md documents for every design.
TOP = (
    "format_version", "name", "family", "flown", "sample_time_s", "delay_s", "delay_samples",
    "inputs", "input_units", "outputs", "output_units", "state_space",
)  # fmt: skip


@pytest.mark.parametrize("name", BUNDLED)
def test_json_validates_and_round_trips(name: str) -> None:
    _, _, _, ex = bundled(name)
    tree = ex.as_tree()
    doc = json.loads(json_text(tree))
    assert validate(doc, schema()) == []
    back = read_json(json_text(tree))
    # exact: 17 significant digits round-trip every double
    np.testing.assert_array_equal(back["state_space"]["A"], ex.state_space.A)
    assert back["inputs"] == [s.name for s in ex.inputs]
    if ex.pd is not None:
        np.testing.assert_array_equal(back["pd"]["sos"]["y"], ex.pd.sos[1])
    if ex.mpc is not None:
        np.testing.assert_array_equal(back["mpc"]["H"], ex.mpc.H)
        assert back["mpc"]["horizon"] == ex.mpc.horizon


def test_schema_rejects_broken_documents() -> None:
    _, _, _, ex = bundled("seed_lqg")
    doc = json.loads(json_text(ex.as_tree()))
    s = schema()
    bad = dict(doc, family="pid")
    assert any("family" in e for e in validate(bad, s))
    bad = {k: v for k, v in doc.items() if k != "state_space"}
    assert any("state_space" in e for e in validate(bad, s))
    bad = dict(doc, sample_time_s=0.0)
    assert any("sample_time_s" in e for e in validate(bad, s))
    bad = dict(doc, extra=1)
    assert any("extra" in e for e in validate(bad, s))
    est = dict(doc["estimator"], M={"shape": [2, 2], "data": ["x"]})
    assert any("estimator.M.data" in e for e in validate(dict(doc, estimator=est), s))


def test_read_json_checks_shapes() -> None:
    text = json.dumps({"a": {"shape": [2, 2], "data": [1.0, 2.0, 3.0]}})
    with pytest.raises(AcsInputError, match=r"\$\.a: 3 numbers for shape \[2, 2\]"):
        read_json(text)


@pytest.mark.parametrize("name", BUNDLED)
def test_mat_loads_with_documented_names(name: str, tmp_path: Path) -> None:
    _, _, _, ex = bundled(name)
    path = tmp_path / "controller.mat"
    path.write_bytes(mat_bytes(ex.as_tree()))
    m = scipy.io.loadmat(path, squeeze_me=False, struct_as_record=False)
    for k in TOP:
        assert k in m, k
    ss = m["state_space"][0, 0]
    np.testing.assert_array_equal(ss.A, ex.state_space.A)
    np.testing.assert_array_equal(ss.D, ex.state_space.D)
    assert float(m["sample_time_s"][0, 0]) == ex.dt
    assert [str(c[0]) for c in m["inputs"].ravel()] == [s.name for s in ex.inputs]
    if ex.pd is not None:
        np.testing.assert_array_equal(m["pd"][0, 0].sos[0, 0].z, ex.pd.sos[2])
    if ex.estimator is not None:
        np.testing.assert_array_equal(m["estimator"][0, 0].M, ex.estimator.M)
    if ex.mpc is not None:
        np.testing.assert_array_equal(m["mpc"][0, 0].H, ex.mpc.H)


def test_c_double_is_exact() -> None:
    for x in (0.1, -1.0 / 3.0, 5e-324, 1.7976931348623157e308, 1.0, -0.0, 1e22):
        assert float(c_double(x)) == x
    assert c_double(np.inf) == "HUGE_VAL"


@pytest.mark.skipif(find_compiler() is None, reason="no C compiler")
@pytest.mark.parametrize("name", ["seed_pd_notch", "seed_mpc"])
def test_constants_header_compiles_and_reads_back(name: str, tmp_path: Path) -> None:
    _, _, _, ex = bundled(name)
    prefix = ex.name
    (tmp_path / "k.h").write_text(header_text(ex.as_tree(), prefix=prefix))
    P = prefix.upper()
    # print every entry of D and the sample time with 17 digits; compare exactly
    (tmp_path / "m.c").write_text(
        '#include <stdio.h>\n#include "k.h"\nint main(void) { int i, j;\n'
        f'printf("%.17g\\n", {P}_SAMPLE_TIME_S);\n'
        f"for (i = 0; i < {P}_STATE_SPACE_D_ROWS; ++i) for (j = 0; j < {P}_STATE_SPACE_D_COLS;"
        f' ++j) printf("%.17g\\n", {P}_STATE_SPACE_D[i][j]);\nreturn 0; }}\n'
    )
    exe = tmp_path / "m"
    subprocess.run([find_compiler(), *CFLAGS, "-Wno-unused-const-variable", "-o", str(exe),
                    str(tmp_path / "m.c")], check=True)  # fmt: skip
    vals = [float(v) for v in subprocess.run([str(exe)], capture_output=True, text=True,
                                             check=True).stdout.split()]  # fmt: skip
    assert vals[0] == ex.dt
    np.testing.assert_array_equal(np.array(vals[1:]), ex.state_space.D.ravel())


def test_write_files_refuses_to_overwrite_outside_reports(tmp_path: Path) -> None:
    _, _, _, ex = bundled("seed_pd_notch")
    files = export_contents(ex, ("json",))
    write_files(files, tmp_path)
    with pytest.raises(AcsInputError, match="exists; pass --force"):
        write_files(files, tmp_path)
    write_files(files, tmp_path, force=True)
    with pytest.raises(AcsInputError, match="--format 'xml'"):
        export_contents(ex, ("xml",))
