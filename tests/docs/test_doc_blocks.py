"""Every fenced code block of README.md and docs/*.md runs (conventions: ``doc_blocks.py``).

The fast test checks every block statically (info string present, TOML/JSON/YAML parse and
complete files load, python compiles, every shell line is a known command). The per-page
tests run the blocks in a temporary copy of the repository (cwd = its root, so every output
lands in the copy) and compare the numbers of each ``text output`` block with what the block
prints now. Pages whose blocks design, fly or report are ``slow`` (minutes each).
"""

from __future__ import annotations

import json
import shutil
import tomllib
from pathlib import Path

import pytest

from tests.docs.doc_blocks import (
    PAGES,
    REPO,
    SKIPPED_COMMANDS,
    Block,
    blocks,
    compare_numbers,
    numbers,
    run_command,
    run_python,
    shell_commands,
)

ALL_BLOCKS = [b for page in PAGES for b in blocks(page)]
LANGS = {"python", "sh", "toml", "json", "yaml", "text", "c"}  # c: generated-code excerpts, not run

#: Pages whose blocks take minutes (controller designs, flights, reports, margin sweeps).
SLOW_PAGES = {
    "README.md",
    "analysis.md",
    "campaigns.md",
    "flight-code.md",
    "design.md",
    "review.md",
    "tutorial.md",
    "verification.md",
}


def _id(b: Block) -> str:
    return b.where()


def test_every_page_has_blocks_found() -> None:
    assert (REPO / "docs" / "tutorial.md") in PAGES
    assert len(ALL_BLOCKS) > 40  # the pages have ~70 blocks; an extraction bug finds none


@pytest.mark.parametrize("block", ALL_BLOCKS, ids=_id)
def test_block_is_well_formed(block: Block, tmp_path: Path) -> None:
    assert block.lang in LANGS, f"{block.where()}: fence info {block.info!r}: say what it is"
    if block.lang == "toml":
        doc = tomllib.loads(block.text)
        _load_complete_toml(doc, block, tmp_path)
    elif block.lang == "json":
        json.loads(block.text)
    elif block.lang == "yaml":
        yaml = pytest.importorskip("yaml")
        yaml.safe_load(block.text)
    elif block.lang == "python":
        compile(block.text, block.where(), "exec")
    elif block.lang == "sh":
        for cmd in shell_commands(block):
            _check_command(cmd, block)


def _check_command(cmd: list[str], block: Block) -> None:
    head = cmd[0]
    if head in ("acs", ".venv/bin/acs"):
        from acs.cli.main import build_parser

        choices = build_parser()._subparsers._group_actions[0].choices  # noqa: SLF001
        assert cmd[1] in choices, f"{block.where()}: no acs command {cmd[1]!r}"
    elif head in ("python", "python3") and len(cmd) > 1 and cmd[1].endswith(".py"):
        assert (REPO / cmd[1]).is_file(), f"{block.where()}: no script {cmd[1]}"
    else:
        assert head in SKIPPED_COMMANDS, f"{block.where()}: unknown command {' '.join(cmd)!r}"


def _load_complete_toml(doc: dict, block: Block, tmp_path: Path) -> None:
    """A complete file (``schema_version`` and its required keys) goes through its loader;
    a fragment is only parsed."""
    if "schema_version" not in doc or "illustrative" in block.info:
        return  # a fragment, or a listing of every key of every kind (not one file)
    text = block.text
    if "bus" in doc:
        kind = "model"
    elif "sampler" in doc and "design" in doc:
        kind = "campaign"
        # the design is named relative to the campaign file (designs/campaigns/ in the repo)
        design = (REPO / "designs" / "campaigns" / doc["design"]).resolve()
        text = text.replace(f'"{doc["design"]}"', f'"{design.as_posix()}"', 1)
    elif "controller" in doc and "family" in doc.get("controller", {}):
        kind = "design"
    elif "name" in doc:
        kind = "scenario"
    elif "input" in doc or "initial" in doc:
        kind = "openloop"
    else:
        pytest.fail(f"{block.where()}: a complete file of no known kind")
    # Written to tmp_path; scenarios resolve nothing relative to their folder.
    path = tmp_path / f"{kind}.toml"
    path.write_text(text, encoding="utf-8")
    from acs.io.model_file import load_model

    seed = load_model(REPO / "models" / "seed_sat.toml")
    if kind == "scenario":
        from acs.io.scenario_file import load_scenario

        load_scenario(path, orbit=seed.orbit)
    elif kind == "openloop":
        from acs.io.openloop_file import load_openloop

        load_openloop(path).build(seed)  # build() checks [initial] against the model
    elif kind == "model":
        load_model(path)
    elif kind == "campaign":
        from acs.io.campaign_file import load_campaign

        load_campaign(path)
    else:
        from acs.io.design_file import load_design

        load_design(path)


# ----------------------------------------------------------------------------- running


@pytest.fixture
def repo_copy(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The repository's inputs copied to ``tmp_path`` (cwd), so blocks write only there."""
    root = tmp_path / "repo"
    root.mkdir()
    for name in ("models", "designs", "examples", "docs"):
        shutil.copytree(REPO / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy(REPO / "README.md", root)
    monkeypatch.chdir(root)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    return root


def run_page(page: Path) -> list[str]:
    """Run every block of ``page`` in order (cwd = the copy); returns the skip notes."""
    page_blocks = blocks(page)
    namespace: dict = {"__name__": "__doc_block__"}
    notes: list[str] = []
    printed: str | None = None
    for block in page_blocks:
        if block.is_output:
            assert printed is not None, f"{block.where()}: output block after nothing run"
            compare_numbers(block.text, printed, where=block.where())
            printed = None
            continue
        printed = None
        if not block.runnable:
            continue
        if block.lang == "python":
            printed = run_python(block, namespace)
        else:
            chunks = []
            for cmd in shell_commands(block):
                code, out = run_command(cmd)
                if code is None:
                    notes.append(f"{block.where()}: skipped {' '.join(cmd)!r}: {out}")
                    continue
                assert code == 0, f"{block.where()}: {' '.join(cmd)!r} exited {code}:\n{out}"
                chunks.append(out)
            printed = "".join(chunks)
    return notes


def _page_param(page: Path):  # noqa: ANN202
    marks = [pytest.mark.slow] if page.name in SLOW_PAGES else []
    return pytest.param(page, id=page.name, marks=marks)


@pytest.mark.parametrize("page", [_page_param(p) for p in PAGES])
def test_page_runs(page: Path, repo_copy: Path) -> None:
    notes = run_page(page)  # the page's blocks, run in the copy (cwd)
    for note in notes:  # every skipped line has its recorded reason
        assert note.split(": ", 2)[-1] in SKIPPED_COMMANDS.values()


# ----------------------------------------------------------------------------- the checker


def test_numbers_drop_timings_and_paths() -> None:
    text = "wrote reports/x/design.json, a.npz (0.72 s); 20 states (ad; 336 ms) 9x real time"
    assert numbers(text) == [20.0]


def test_compare_numbers_catches_a_changed_value() -> None:
    compare_numbers("gain 18.13 dB, PM 57.12 deg", "gain 18.13 dB, PM 57.12 deg", where="x")
    compare_numbers("gain 18.13 dB", "gain 18.14 dB", where="x")  # last printed digit
    with pytest.raises(AssertionError, match="#2"):
        compare_numbers("gain 18.13 dB, PM 57.12 deg", "gain 18.13 dB, PM 51.12 deg", where="x")
    with pytest.raises(AssertionError, match="numbers"):
        compare_numbers("a 1 b 2", "a 1 b 2 c 3", where="x")
    compare_numbers("a 1\n...\nc 3", "a 1 b 2 c 3", where="x")  # elided lines


def test_skipped_commands_give_their_reason() -> None:
    assert run_command(["pytest", "designs/"]) == (None, SKIPPED_COMMANDS["pytest"])
    with pytest.raises(AssertionError, match="unknown command"):
        run_command(["make", "all"])
