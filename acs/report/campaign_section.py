"""The campaign section of a design report, from a campaign's results folder
(``acs campaign``, ``docs/campaigns.md``): the statistics table, per quantity the empirical
CDF with its requirement line and the scatter against its most influential parameters, the
worst samples with their parameters, the worst-case search.

An edge module: it reads the results files and draws; every number comes from them."""

from __future__ import annotations

import html
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from acs.errors import AcsInputError
from acs.io.campaign_results import HEADER, read_rows
from acs.plotting.campaign import plot_quantity_cdf, plot_quantity_scatter
from acs.report.figures import ReportFigure

#: Parameters shown against each quantity (the most influential by |rank correlation|).
SCATTER_PARAMETERS = 2
#: Worst samples listed per quantity.
WORST_LISTED = 5


@dataclass(frozen=True)
class CampaignSection:
    """``html`` (a fragment: ``<h2>`` and below), ``figures`` (in section order) and
    ``document`` (the JSON of the section: summary, worst case, the worst rows)."""

    html: str
    figures: list[ReportFigure] = field(default_factory=list)
    document: dict[str, Any] = field(default_factory=dict)


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise AcsInputError(
            f"campaign results: {path} not found (run acs campaign first)"
        ) from None
    except (OSError, ValueError) as exc:
        raise AcsInputError(f"campaign results: cannot read {path} ({exc})") from None


def _fmt(v: Any, digits: int = 4) -> str:
    if v is None:
        return "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _table(head: list[str], rows: list[list[str]]) -> str:
    e = html.escape
    out = ["<table><tr>" + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        out.append("<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>")
    return "".join(out) + "</table>"


def statistics_rows(summary: dict[str, Any]) -> list[list[str]]:
    """One row per requirement: limit, min, mean, max, std, failures, the failure
    probability, its confidence interval and upper bound, the verdict."""
    rows = []
    for q in summary["requirements"]:
        s = q["summary"]
        lo, hi = q["interval"]
        verdict = {True: "PASS", False: "FAIL", None: "-"}[q["passed"]]
        rows.append([
            q["id"], f"{q['sense']} {q['limit']:g}", _fmt(s["min"]), _fmt(s["mean"]),
            _fmt(s["max"]), _fmt(s["std"]), f"{q['failures']}/{summary['samples']}",
            f"{q['failure_probability']:.4f}", f"{lo:.4f} .. {hi:.4f}",
            f"{q['upper_bound']:.4f}", verdict,
        ])  # fmt: skip
    return rows


STAT_HEAD = ["requirement", "limit", "min", "mean", "max", "std", "failing",
             "P(fail)", "interval", "upper bound", "verdict"]  # fmt: skip


def campaign_section(results: Path, *, fig_prefix: str = "campaign") -> CampaignSection:
    """The report section of the campaign whose results are in the folder ``results``: the
    statistics table, per requirement the empirical CDF with its requirement line and the
    scatter against its most influential parameters, the worst samples and the
    worst-case search."""
    results = Path(results)
    header = _read_json(results / HEADER)
    summary = _read_json(results / "summary.json")
    worst_path = results / "worst_case.json"
    worst = _read_json(worst_path)["worst"] if worst_path.is_file() else []
    rows = sorted(read_rows(results), key=lambda r: r["sample"])
    names = list(header["parameters"])
    e = html.escape
    out = [
        f"<h2>Robustness campaign: {e(summary['campaign'])}</h2>",
        f"<p>{summary['samples']} samples ({e(header['sampler'])}, seed {header['seed']}, "
        f"analysis {e(header.get('analysis', 'full'))}), {summary['errors']} raised; "
        f"uncertain: {e(', '.join(names))}. Intervals: Clopper-Pearson at "
        f"{summary['confidence']:.0%}; claiming {summary['claim']['probability']:.2%} at "
        f"{summary['claim']['confidence']:.0%} needs "
        f"{summary['claim']['samples_needed_zero_failures']} samples without a failure.</p>",
        _table(STAT_HEAD, statistics_rows(summary)),
    ]
    figs: list[ReportFigure] = []
    by_sample = {r["sample"]: r for r in rows}
    worst_rows: dict[str, list[dict[str, Any]]] = {}
    for q in summary["requirements"]:
        rid = q["id"]
        vals = [r["values"].get(rid) for r in rows]
        missing = sum(v is None for v in vals)
        cdf = plot_quantity_cdf(rid, vals, limit=q["limit"], sense=q["sense"], missing=missing)
        top = [(p, r) for p, r in q["sensitivity"] if r is not None][:SCATTER_PARAMETERS]
        figs.append(ReportFigure(
            name=f"{fig_prefix}_{rid}_cdf", title=f"Campaign: {rid}, empirical CDF",
            caption=f"{rid} over {len(rows)} samples; dashed: the requirement "
            f"({q['sense']} {q['limit']:g}); unstable or raised samples count as failing.",
            figure=cdf,
        ))  # fmt: skip
        if top:
            sc = plot_quantity_scatter(
                rid, vals, {p: [r["parameters"][p] for r in rows] for p, _ in top},
                limit=q["limit"], rho=dict(top),
            )  # fmt: skip
            figs.append(ReportFigure(
                name=f"{fig_prefix}_{rid}_scatter",
                title=f"Campaign: {rid} against its most influential parameters",
                caption="rho: Spearman rank correlation over the samples.", figure=sc,
            ))  # fmt: skip
        listed = [by_sample[k] for k in q["worst_samples"][:WORST_LISTED] if k in by_sample]
        worst_rows[rid] = listed
        out.append(f"<h3>{e(rid)}: worst samples</h3>")
        out.append(_table(
            ["sample", rid, "passed", *names],
            [[str(r["sample"]), _fmt(r["values"].get(rid), 6),
              _fmt(r["values"].get(f"{rid}.passed")),
              *(_fmt(r["parameters"][p], 5) for p in names)] for r in listed],
        ))  # fmt: skip
    if worst:
        out.append("<h3>Worst case over the uncertainty box</h3>")
        out.append(_table(
            ["requirement", "worst value", "passed", "found", "evaluations", *names],
            [[w["id"], _fmt(w["value"], 6), _fmt(w["passed"]), w["origin"],
              str(w["evaluations"]), *(_fmt(w["parameters"][p], 5) for p in names)]
             for w in worst],
        ))  # fmt: skip
    doc = {
        "results": str(results),
        "header": header,
        "summary": summary,
        "worst_case": worst,
        "worst_samples": worst_rows,
    }
    return CampaignSection(html="\n".join(out), figures=figs, document=doc)


def results_folder(campaign: Path) -> Path:
    """Where ``acs campaign FILE`` writes by default: ``reports/campaigns/<name>``."""
    from acs.io.campaign_file import load_campaign

    return Path("reports") / "campaigns" / load_campaign(campaign).name


def design_campaign_section(campaign: Path, results: Path | None = None) -> CampaignSection:
    """The section of the campaign a design file names (``campaign = "..."``): from its
    results (default :func:`results_folder`) when they exist and belong to that campaign
    file (its SHA-256 in the results header), else a note saying how to run it."""
    from acs.io.campaign_results import file_hash

    campaign = Path(campaign)
    results = results_folder(campaign) if results is None else Path(results)
    e = html.escape
    why = ""
    hp = results / HEADER
    if not (results / "summary.json").is_file() or not hp.is_file():
        why = f"no results in {results}"
    else:
        sha = _read_json(hp).get("sha256", {}).get("campaign")
        if sha != file_hash(campaign):
            why = f"the results in {results} belong to another version of {campaign.name}"
    if why:
        note = (
            f"<h2>Robustness campaign</h2><p>{e(why)}: run <code>acs campaign "
            f"{e(str(campaign))}</code> first.</p>"
        )
        return CampaignSection(html=note, document={"results": str(results), "missing": why})
    return campaign_section(results)


__all__ = [
    "STAT_HEAD",
    "CampaignSection",
    "campaign_section",
    "design_campaign_section",
    "results_folder",
    "statistics_rows",
]
