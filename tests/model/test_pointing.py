"""Pointing outputs follow the operating hinge angle."""

from __future__ import annotations

import dataclasses

import numpy as np

from acs.model.spec import rotation_matrix
from acs.model.truncated_model import linear_model
from tests.model.conftest_models import seed_sat


def test_pointing_output_of_hinged_appendage_rotates_with_hinge_angle():
    """A node on the hinged panel: its elastic-rotation row at phi0 is the phi = 0 row
    rotated by R(e, phi0) (round-off: 1e-12), and the hinge column is the axis e."""
    sc = seed_sat()
    pan = sc.appendage("panel")
    pan = dataclasses.replace(pan, pointing_nodes={"tip": int(pan.modes.node_ids[-1])})
    sc = dataclasses.replace(sc, appendages=(sc.appendage("antenna"), pan))
    rows = {}
    for ang in (0.0, np.deg2rad(60.0)):
        lin, _ = linear_model(sc, hinge_angles={"panel": ang})
        outs, states = list(lin.sys.output_labels), list(lin.sys.state_labels)
        i = outs.index("panel_tip_x")
        C = np.array(lin.sys.C)[i : i + 3]
        rows[ang] = (C[:, states.index("panel_q1")], C[:, states.index("panel_phi")])
    R = rotation_matrix(pan.axis, np.deg2rad(60.0))
    np.testing.assert_allclose(rows[np.deg2rad(60.0)][0], R @ rows[0.0][0], atol=1e-12)
    np.testing.assert_allclose(rows[np.deg2rad(60.0)][1], pan.axis, atol=1e-15)
