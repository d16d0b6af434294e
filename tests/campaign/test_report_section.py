"""The campaign section of a design report (acs/report/campaign_section.py) and its figures
(acs/plotting/campaign.py), on a results folder written by the campaign's own store and
summary from closed-form rows."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from acs.campaign.spec import Statistics
from acs.campaign.summary import campaign_summary
from acs.io.campaign_results import ResultStore, file_hash, write_json
from acs.io.design_file import load_design
from acs.plotting.campaign import empirical_cdf
from acs.report.campaign_section import campaign_section, design_campaign_section

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "designs" / "campaigns" / "seed_pd_notch.toml"


def test_empirical_cdf_against_counting():
    rng = np.random.default_rng(3)
    v = np.round(rng.normal(size=200), 1)  # ties on purpose
    x, F = empirical_cdf([*v.tolist(), None, math.nan])
    assert x.size == 200 and np.all(np.diff(x) >= 0)
    # brute force: the fraction of samples <= x is reached at the last of its ties
    for i in range(x.size):
        if i + 1 == x.size or x[i + 1] > x[i]:
            assert F[i] == np.count_nonzero(v <= x[i]) / 200


def _results(tmp_path: Path, campaign: Path) -> Path:
    """20 rows of q = a - 0.3 (a = k / 19) against min 0: the samples with a < 0.3 fail."""
    out = tmp_path / "res"
    header = {"campaign": "t", "sampler": "monte_carlo", "seed": 1, "samples": 20,
              "parameters": ["a", "b"], "quantities": ["q"], "analysis": "fast",
              "sha256": {"campaign": file_hash(campaign)}}  # fmt: skip
    store = ResultStore(out, header, resume=False)
    rows = []
    for k in range(20):
        a, b = k / 19, (7 * k % 20) / 19
        row = {"sample": k, "parameters": {"a": a, "b": b},
               "values": {"q": a - 0.3, "q.passed": a - 0.3 >= 0.0, "stable": True},
               "status": "ok", "error": "", "wall_s": 0.0}  # fmt: skip
        store.append(row)
        rows.append(row)
    store.close()
    s = campaign_summary("t", [("q", "min", 0.0)], rows, ["a", "b"], Statistics())
    write_json(out / "summary.json", s)
    w = {"id": "q", "value": -0.3, "limit": 0.0, "passed": False,
         "parameters": {"a": 0.0, "b": 0.5}, "origin": "corner", "evaluations": 4}  # fmt: skip
    worst = {"campaign": "t", "worst": [w]}
    write_json(out / "worst_case.json", worst)
    return out


def test_section_tables_and_figures(tmp_path):
    camp = tmp_path / "c.toml"
    camp.write_text("# stand-in\n")
    sec = campaign_section(_results(tmp_path, camp))
    # a < 0.3 for k = 0..5 (5/19 = 0.263 < 0.3 <= 6/19): 6 of 20 fail
    assert "6/20" in sec.html and "0.3000" in sec.html
    # the worst samples are the 5 smallest q: samples 0..4, in that order
    assert sec.document["summary"]["requirements"][0]["worst_samples"] == [0, 1, 2, 3, 4]
    listed = [r["sample"] for r in sec.document["worst_samples"]["q"]]
    assert listed == [0, 1, 2, 3, 4]
    assert "Worst case over the uncertainty box" in sec.html and "corner" in sec.html
    # one CDF and one scatter (against a, the parameter q is a function of: rho = +1 first)
    assert [f.name for f in sec.figures] == ["campaign_q_cdf", "campaign_q_scatter"]
    assert sec.document["summary"]["requirements"][0]["sensitivity"][0] == ["a", 1.0]
    ax = sec.figures[0].figure.axes[0]
    assert "6 of 20 samples fail" in ax.get_title()
    json.dumps(sec.document)  # JSON-ready


def test_design_section_needs_matching_results(tmp_path):
    camp = tmp_path / "c.toml"
    camp.write_text("# stand-in\n")
    res = _results(tmp_path, camp)
    assert "6/20" in design_campaign_section(camp, res).html
    camp.write_text("# edited after the run\n")
    sec = design_campaign_section(camp, res)
    assert "another version" in sec.html and not sec.figures
    sec = design_campaign_section(camp, tmp_path / "none")
    assert "no results" in sec.html and "acs campaign" in sec.html


def test_design_file_names_its_campaign(tmp_path):
    d = tmp_path / "designs"
    shutil.copytree(ROOT / "designs", d, ignore=shutil.ignore_patterns("*.json"))
    shutil.copytree(ROOT / "models", tmp_path / "models")
    p = d / "seed_pd_notch.toml"
    text = p.read_text()
    p.write_text(
        text.replace(
            'model = "../models', 'campaign = "campaigns/seed_pd_notch.toml"\nmodel = "../models', 1
        )
    )
    assert load_design(p).campaign == (d / "campaigns" / "seed_pd_notch.toml").resolve()
    p.write_text(
        text.replace(
            'model = "../models', 'campaign = "campaigns/none.toml"\nmodel = "../models', 1
        )
    )
    with pytest.raises(Exception, match="campaign: file not found"):
        load_design(p)


@pytest.mark.slow
def test_acs_report_includes_the_campaign(tmp_path):
    """A 4-sample margin-only campaign, then acs report --no-fly of the seed design naming
    it: the page, the PDF and the JSON hold the campaign section."""
    d = tmp_path / "designs"
    shutil.copytree(ROOT / "designs", d)
    shutil.copytree(ROOT / "models", tmp_path / "models")
    p = d / "seed_pd_notch.toml"
    named = 'campaign = "campaigns/seed_pd_notch.toml"\nmodel = "../models'
    p.write_text(p.read_text().replace('model = "../models', named, 1))
    camp = d / "campaigns" / "seed_pd_notch.toml"
    camp.write_text(
        camp.read_text().replace(
            "samples = 200", 'samples = 4\nrequirements = ["rigid-gm", "rigid-pm"]'
        )
    )
    env = {"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}
    run = [sys.executable, "-m", "acs.cli.main"]
    r = subprocess.run([*run, "campaign", str(camp), "--no-worst-case", "--no-progress"],
                       cwd=tmp_path, env=env, capture_output=True, text=True)  # fmt: skip
    assert r.returncode in (0, 1), r.stderr
    r = subprocess.run([*run, "report", str(p), "--no-fly", "--out", str(tmp_path / "rep")],
                       cwd=tmp_path, env=env, capture_output=True, text=True)  # fmt: skip
    assert r.returncode in (0, 1), r.stderr
    rep = next((tmp_path / "rep").rglob("index.html")).parent
    page = (rep / "index.html").read_text()
    assert "Robustness campaign: seed_pd_notch_mc" in page and "rigid-gm: worst samples" in page
    assert (rep / "fig" / "campaign_rigid-gm_cdf.png").is_file()
    doc = json.loads((rep / "margins.json").read_text())
    assert doc["campaign"]["summary"]["samples"] == 4
    assert (rep / "report.pdf").stat().st_size > 0
