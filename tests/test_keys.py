"""Cache content keys (acs.keys): equal data, equal keys; one bit or one field apart, different."""

from __future__ import annotations

import numpy as np
import pytest

from acs.hardware.actuators import ActuatorSet, IdealTorque, ReactionWheels, pyramid_axes
from acs.keys import content_key


def test_equal_content_equal_key_and_one_ulp_differs() -> None:
    a = ActuatorSet(torque=IdealTorque())
    assert content_key(a) == content_key(ActuatorSet(torque=IdealTorque()))
    x = np.array([1.0, 2.0])
    y = x.copy()
    y[1] = np.nextafter(2.0, 3.0)  # one ulp: repr-based keys used to round such changes
    assert content_key(x) != content_key(y)
    assert hash(content_key({"k": x})) == hash(content_key({"k": x.copy()}))


def test_other_types_and_fields_differ() -> None:
    assert content_key(1) != content_key(1.0) != content_key("1")
    assert content_key(np.zeros(2)) != content_key(np.zeros((2, 1)))

    def wheels(limit: float) -> ReactionWheels:
        return ReactionWheels(
            axes=pyramid_axes(4), J_spin=np.full(4, 0.05), torque_limit=limit, momentum_limit=12.0
        )

    assert content_key(wheels(0.3)) == content_key(wheels(0.3))
    assert content_key(wheels(0.3)) != content_key(wheels(np.nextafter(0.3, 1.0)))
    with pytest.raises(TypeError, match="no content key"):
        content_key(object())
