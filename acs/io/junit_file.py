"""JUnit XML for CI dashboards: one ``<testsuite>`` per design, one ``<testcase>`` per check
item (requirement, stability check, baseline)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path


def write_junit(path: Path, suites: Sequence[tuple[str, float, Sequence[object]]]) -> Path:
    """``suites``: (design name, seconds, items with ``name``, ``passed``, ``skipped``,
    ``message``)."""
    root = ET.Element("testsuites", name="acs check")
    for name, seconds, items in suites:
        fails = sum(1 for i in items if not i.passed and not i.skipped)  # type: ignore[attr-defined]
        skips = sum(1 for i in items if i.skipped)  # type: ignore[attr-defined]
        s = ET.SubElement(
            root,
            "testsuite",
            name=name,
            tests=str(len(items)),
            failures=str(fails),
            skipped=str(skips),
            errors="0",
            time=f"{seconds:.3f}",
        )
        for i in items:
            c = ET.SubElement(s, "testcase", classname=name, name=i.name)  # type: ignore[attr-defined]
            if i.skipped:  # type: ignore[attr-defined]
                ET.SubElement(c, "skipped", message=i.message)  # type: ignore[attr-defined]
            elif not i.passed:  # type: ignore[attr-defined]
                f = ET.SubElement(c, "failure", message=i.message)  # type: ignore[attr-defined]
                f.text = i.message  # type: ignore[attr-defined]
    from acs.io.atomic import atomic_path

    path = Path(path)
    with atomic_path(path) as tmp:
        ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    return path


__all__ = ["write_junit"]
