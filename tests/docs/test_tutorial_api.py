"""The tutorial's Python API path (issue 13 acceptance): each step is under 5 lines, and the
model and design steps run as printed from a fresh interpreter (a subprocess: nothing of the
test process imported), printing what the tutorial's output blocks say. The analysis and
review steps run in the tutorial's page run (tests/docs/test_doc_blocks.py, slow)."""

from __future__ import annotations

import subprocess
import sys

from tests.docs.doc_blocks import REPO, blocks

PAGE = REPO / "docs" / "tutorial.md"


def _python_steps():  # noqa: ANN202
    """The tutorial's Python blocks, each with the output block that follows it."""
    found = blocks(PAGE)
    out = []
    for k, b in enumerate(found):
        if b.lang == "python" and b.runnable:
            nxt = found[k + 1] if k + 1 < len(found) else None
            out.append((b, nxt.text if nxt is not None and nxt.is_output else None))
    return out


def code_lines(text: str) -> list[str]:
    return [x for x in text.splitlines() if x.strip() and not x.strip().startswith("#")]


def test_every_api_step_is_under_five_lines() -> None:
    steps = _python_steps()
    assert len(steps) >= 4  # model, design + loop, analysis + plot, review
    for b, _ in steps:
        assert len(code_lines(b.text)) < 5, b.where()
    assert steps[0][0].text.startswith("import acs")  # the first step starts from nothing
    joined = "\n".join(b.text for b, _ in steps)
    for name in ("acs.load_model", "acs.load_design", "d.loop()", "acs.analyse", "acs.plot"):
        assert name in joined, name


def test_model_and_design_steps_from_a_fresh_interpreter() -> None:
    (model, model_out), (design, design_out) = _python_steps()[:2]
    assert model_out and design_out
    script = model.text + "\n" + design.text + "\nprint(type(loop).__name__)\n"
    run = subprocess.run(
        [sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.splitlines()
    assert lines[0] == model_out.strip()
    assert lines[1] == design_out.strip()
    assert lines[2] == "FeedbackLoop"
