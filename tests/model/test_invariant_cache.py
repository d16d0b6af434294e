"""Modal invariants are computed once per modal data object (issue 16: ``acs modes`` computed
them three times per appendage), and new data gets new invariants."""

from __future__ import annotations

import dataclasses

import numpy as np

from acs.model import invariants as inv_module
from acs.model.invariants import invariants
from acs.model.nonlinear import plant_parts
from tests.model.conftest_models import seed_sat


def test_invariants_computed_once_per_modal_data(monkeypatch) -> None:  # noqa: ANN001
    sc = seed_sat()
    calls = []

    def counting(modes):  # noqa: ANN001, ANN202
        calls.append(id(modes))
        return invariants(modes)

    monkeypatch.setattr(inv_module, "invariants", counting)
    inv_module._INVARIANTS.clear()
    first = plant_parts(sc)
    again = plant_parts(sc, {a.name: np.arange(2) for a in sc.appendages})
    assert len(calls) == len(sc.appendages)  # the second call computed nothing
    for a, b in zip(first, again, strict=True):
        # oracle: the invariants computed directly, and the selection of the cached ones
        direct = invariants(a.spec.modes)
        np.testing.assert_array_equal(a.inv.M_q, direct.M_q)
        np.testing.assert_array_equal(b.inv.M_q, direct.select(np.arange(2)).M_q)
    # new data (nodes moved 0.1 m along x): new invariants, not the cached ones
    app = sc.appendages[0]
    moved = dataclasses.replace(app.modes, r=app.modes.r + np.array([0.1, 0.0, 0.0]))
    sc2 = dataclasses.replace(sc, appendages=(dataclasses.replace(app, modes=moved),))
    inv2 = plant_parts(sc2)[0].inv
    assert len(calls) == len(sc.appendages) + 1
    np.testing.assert_allclose(inv2.S0, first[0].inv.S0 + [0.1 * first[0].inv.mass, 0, 0])
