# ruff: noqa: E501  (fixed-width solver lines and long literal inputs)
"""Defects 7, 8 and 9 of issue 12: where outputs may go, and that they appear whole or not at all."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from acs.cli.main import main
from acs.io.atomic import ResultSet, atomic_path, in_project_reports
from tests.robust import synth

DESIGN = Path(__file__).resolve().parents[2] / "designs" / "seed_pd_notch.toml"


def _project(tmp_path, monkeypatch) -> dict[str, Path]:
    proj = tmp_path / "proj"
    proj.mkdir()
    monkeypatch.chdir(proj)
    f06, _, bdf = synth.write_nastran(proj)
    return {
        "model": synth.write_model(proj, "npz"),
        "ol": synth.write_openloop(proj / "ol.toml"),
        "cl": synth.write_closedloop(proj / "cl.toml"),
        "f06": f06,
        "bdf": bdf,
    }


def _argv(cmd: str, f: dict[str, Path], out: Path) -> list[str]:
    return {
        "simulate": ["simulate", f["model"], "--scenario", f["ol"], "--out", out / "o.csv"],
        "linearise": ["linearise", f["model"], "--out", out / "l.npz"],
        "import-nastran": ["import-nastran", f["f06"], f["bdf"], "--units", "m-kg-s", "--out", out / "a.npz"],
        "design": ["design", DESIGN, "--out", out],
        "verify": ["verify", f["model"], "--scenario", f["cl"], "--out", out],
    }[cmd]  # fmt: skip


COMMANDS = ("simulate", "linearise", "import-nastran", "design", "verify")


@pytest.mark.parametrize("cmd", COMMANDS)
def test_parent_that_is_a_file_is_refused_before_computing(tmp_path, monkeypatch, capsys, cmd):
    f = _project(tmp_path, monkeypatch)
    (tmp_path / "afile").write_text("x")
    out = tmp_path / "afile" / "sub"
    assert main([str(a) for a in _argv(cmd, f, out)]) == 2
    err = capsys.readouterr().err
    assert "is a file, not a folder" in err or "not a folder" in err
    assert (tmp_path / "afile").read_text() == "x"


@pytest.mark.parametrize("cmd", COMMANDS)
def test_unwritable_folder_is_refused_before_computing(tmp_path, monkeypatch, capsys, cmd):
    """Read-only (or immutable, for root) folder: refused by the probe, nothing computed."""
    f = _project(tmp_path, monkeypatch)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    immutable = os.geteuid() == 0
    if immutable:  # root writes into 0555 folders: make it immutable instead
        if shutil.which("chattr") is None or subprocess.run(["chattr", "+i", str(ro)]).returncode:
            pytest.skip("root without chattr +i: no unwritable folder to test with")
    try:
        assert main([str(a) for a in _argv(cmd, f, ro / "out")]) == 2
        assert "cannot write in" in capsys.readouterr().err
        assert list(ro.iterdir()) == []
    finally:
        if immutable:
            subprocess.run(["chattr", "-i", str(ro)], check=True)
        ro.chmod(0o755)


def test_late_io_error_is_a_message_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    """A full disk during the write: exit 2 with the error, no partial file left."""
    f = _project(tmp_path, monkeypatch)
    out = tmp_path / "proj" / "reports" / "o.csv"

    def full(path, *a, **k):
        Path(path).write_text("partial")
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr("acs.cli.simulate.np.savetxt", full)
    code = main([str(a) for a in ["simulate", f["model"], "--scenario", f["ol"], "--out", out]])
    assert code == 2 and "No space left on device" in capsys.readouterr().err
    assert not out.parent.exists() or list(out.parent.iterdir()) == []


def test_only_the_projects_own_reports_folder_is_replaced_without_force(
    tmp_path, monkeypatch, capsys
):
    """Defect 9: any ancestor named reports used to count (``--out /x/reports/q1/mine.csv``)."""
    f = _project(tmp_path, monkeypatch)
    user = tmp_path / "x" / "reports" / "q1" / "mine.csv"
    user.parent.mkdir(parents=True)
    user.write_text("mine")
    argv = ["simulate", f["model"], "--scenario", f["ol"], "--out"]
    assert main([str(a) for a in [*argv, user]]) == 2
    assert "--force" in capsys.readouterr().err and user.read_text() == "mine"
    own = tmp_path / "proj" / "reports" / "o.csv"
    own.parent.mkdir()
    own.write_text("old")
    assert main([str(a) for a in [*argv, own]]) == 0
    assert own.read_text().startswith("t,")
    assert main([str(a) for a in [*argv, user, "--force"]]) == 0
    assert in_project_reports(tmp_path / "proj" / "reports" / "a" / "b.csv")
    assert not in_project_reports(tmp_path / "proj" / "reports")  # the folder itself
    assert in_project_reports(
        tmp_path / "d" / "reports" / "f.csv", (tmp_path / "d" / "designs" / "a.toml",)
    )


def test_junit_file_is_not_overwritten_without_force(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    junit = tmp_path / "elsewhere" / "check.xml"
    junit.parent.mkdir()
    junit.write_text("mine")
    assert main(["check", str(DESIGN), "--junit", str(junit), "--no-fly"]) == 2
    err = capsys.readouterr().err
    assert "--junit" in err and "--force" in err and junit.read_text() == "mine"


def test_result_set_appears_whole_or_not_at_all(tmp_path):
    """Defect 8: an interrupt during a result set leaves the previous set, no temporaries."""
    a, b = tmp_path / "r" / "a.csv", tmp_path / "r" / "b.npz"
    with ResultSet() as rs:
        rs.path(a).write_text("old a")
        np.savez(rs.path(b), x=np.zeros(1))
    with pytest.raises(KeyboardInterrupt), ResultSet() as rs:
        rs.path(a).write_text("new a")
        raise KeyboardInterrupt  # Ctrl-C between the two files
    assert a.read_text() == "old a" and sorted(p.name for p in a.parent.iterdir()) == [
        "a.csv",
        "b.npz",
    ]
    with pytest.raises(OSError), atomic_path(tmp_path / "new" / "c.csv") as tmp:
        tmp.write_text("half")
        raise OSError("disk full")
    assert not (tmp_path / "new").exists()  # the folder made for it is gone again too
