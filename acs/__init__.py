"""acs — attitude-control design toolbox for satellites with flexible appendages.

The Python entry points (:mod:`acs.api`; loaded on first use, so ``import acs`` is cheap)::

    import acs
    d = acs.load_design("designs/seed_pd_notch.toml")
    a = acs.analyse(d)
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

_API = ("Design", "analyse", "load_design", "load_model", "load_scenario", "plot")

__all__ = [*_API, "__version__"]


def __getattr__(name: str) -> Any:
    if name in _API:
        from acs import api

        return getattr(api, name)
    raise AttributeError(f"module 'acs' has no attribute {name!r}")
