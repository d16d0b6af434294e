"""pytest plugin (entry point ``pytest11``): ``pytest designs/`` collects every design file.

A ``*.toml`` file is collected when it is an acs design file (``schema_version``,
``model``, ``sampling`` and ``controller`` at its top level; scenario and model files are
not). Each design yields one test item per requirement (named by its id), one per built-in
stability check (``stable-design-plant``, ``stable-full-model``) and ``baseline`` — the same
items and messages as ``acs check`` (:mod:`acs.cli.reviewing`). The design is reviewed once,
when its first item runs. A missing baseline skips the ``baseline`` item.

Options: ``--acs-no-fly`` (skip the nonlinear flights; their requirements are skipped).
Disable the plugin with ``-p no:acs``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import pytest

DESIGN_KEYS = ("schema_version", "model", "sampling", "controller")


def pytest_addoption(parser: pytest.Parser) -> None:
    group = parser.getgroup("acs", "acs design files")
    group.addoption(
        "--acs-no-fly",
        action="store_true",
        default=False,
        help="acs: skip the nonlinear flights of collected design files",
    )


def _is_design(path: Path) -> bool:
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False
    return all(k in doc for k in DESIGN_KEYS)


def pytest_collect_file(parent: pytest.Collector, file_path: Path) -> pytest.Collector | None:
    if file_path.suffix == ".toml" and _is_design(file_path):
        return DesignFile.from_parent(parent, path=file_path)
    return None


class DesignCheckFailure(Exception):
    """A check item failed: its message is the whole report."""


class DesignFile(pytest.File):
    """One design file: its requirements and checks as items."""

    _spec: Any = None
    _check: Any = None
    _error: BaseException | None = None

    def collect(self):  # noqa: ANN201
        from acs.cli.reviewing import load_spec
        from acs.errors import AcsInputError

        try:
            spec = load_spec(self.path, need_requirements=True)
        except AcsInputError as exc:
            raise self.CollectError(f"acs: {exc}") from None
        self._spec = spec
        for r in spec.requirements:
            yield DesignItem.from_parent(self, name=r.id)
        for name in ("stable-design-plant", "stable-full-model", "baseline"):
            yield DesignItem.from_parent(self, name=name)

    def outcome(self) -> Any:
        """The :class:`acs.cli.reviewing.DesignCheck` of this file (computed once)."""
        from acs.cli.reviewing import check_spec

        if self._error is not None:
            raise self._error
        if self._check is None:
            try:
                fly = not self.config.getoption("acs_no_fly")
                self._check = check_spec(self._spec, fly=fly)
            except BaseException as exc:
                self._error = exc
                raise
        return self._check


class DesignItem(pytest.Item):
    def runtest(self) -> None:
        assert isinstance(self.parent, DesignFile)
        chk = self.parent.outcome()
        item = next((i for i in chk.items if i.name == self.name), None)
        if item is None:
            raise DesignCheckFailure(f"{chk.spec.name}: no check item {self.name!r}")
        if item.skipped:
            pytest.skip(item.message)
        if not item.passed:
            raise DesignCheckFailure(item.message)

    def repr_failure(self, excinfo, style=None):  # noqa: ANN001, ANN201
        from acs.errors import AcsInputError

        if isinstance(excinfo.value, DesignCheckFailure | AcsInputError):
            return str(excinfo.value)
        return super().repr_failure(excinfo, style=style)

    def reportinfo(self) -> tuple[Path, int, str]:
        return self.path, 0, f"{self.path.stem}::{self.name}"
