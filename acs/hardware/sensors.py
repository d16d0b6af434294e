"""Sensor models: star tracker, gyro, hinge encoder (pure numerics, seeded noise).

All noise comes from one ``numpy.random.SeedSequence(seed)``, split into an independent
stream per sensor, and is drawn for the whole run before it starts: the same seed gives
bit-identical measurements, and switching one sensor on or off does not change the noise of
the others. A sensor left out of the :class:`SensorSuite` is perfect.

Star tracker
    ``q_meas = q_IB(t - latency) (x) exp(n)``, ``n ~ N(0, diag(noise^2))`` (rad, bus axes),
    a new output every ``1 / rate_hz`` (a whole number of controller samples), held in
    between. The delayed attitude is interpolated (nlerp) between integrator steps.
Gyro
    ``omega_meas = (1 + sf) * omega + b + n_arw``: angle random walk ``arw`` (rad/sqrt(s))
    gives white rate noise of standard deviation ``arw / sqrt(dt)`` per sample (the mean rate
    over the sample); the bias starts at ``bias`` and random-walks with ``rrw``
    (rad/s/sqrt(s)): ``b+ = b + rrw sqrt(dt) xi``; ``sf`` is the scale-factor error per axis.
Hinge encoder
    ``phi_meas = resolution * round((phi + n) / resolution)``, ``n ~ N(0, noise^2)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from acs.errors import AcsInputError
from acs.model.attitude import FloatArray, from_rotvec, qmul4

ARCSEC = np.pi / (180.0 * 3600.0)


def _vec3(value: object, name: str, *, nonneg: bool = True) -> FloatArray:
    v = np.asarray(value, dtype=float).reshape(-1)
    if v.size == 1:
        v = np.full(3, float(v[0]))
    if v.size != 3 or not np.all(np.isfinite(v)) or (nonneg and np.any(v < 0.0)):
        raise AcsInputError(
            f"{name} must be 1 or 3 finite values{' >= 0' if nonneg else ''}, "
            f"got {np.asarray(value).tolist()}"
        )
    return v


@dataclass(frozen=True, kw_only=True)
class StarTracker:
    """``noise`` (3,) rad 1-sigma per bus axis; ``rate_hz`` (None: every sample);
    ``latency`` s (>= 0)."""

    noise: FloatArray = field(default_factory=lambda: np.zeros(3))
    rate_hz: float | None = None
    latency: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "noise", _vec3(self.noise, "star tracker noise"))
        if self.rate_hz is not None and not (np.isfinite(self.rate_hz) and self.rate_hz > 0):
            raise AcsInputError(f"star tracker rate_hz must be > 0, got {self.rate_hz}")
        if not np.isfinite(self.latency) or self.latency < 0.0:
            raise AcsInputError(f"star tracker latency must be >= 0 s, got {self.latency}")


@dataclass(frozen=True, kw_only=True)
class Gyro:
    """``arw`` rad/sqrt(s); ``rrw`` rad/s/sqrt(s); ``bias`` (3,) rad/s; ``scale_factor`` (3,)."""

    arw: float = 0.0
    rrw: float = 0.0
    bias: FloatArray = field(default_factory=lambda: np.zeros(3))
    scale_factor: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for key in ("arw", "rrw"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v < 0.0:
                raise AcsInputError(f"gyro {key} must be >= 0, got {v}")
        object.__setattr__(self, "bias", _vec3(self.bias, "gyro bias", nonneg=False))
        object.__setattr__(
            self, "scale_factor", _vec3(self.scale_factor, "gyro scale_factor", nonneg=False)
        )


@dataclass(frozen=True, kw_only=True)
class HingeEncoder:
    """``resolution`` rad (0: continuous); ``noise`` rad 1-sigma."""

    resolution: float = 0.0
    noise: float = 0.0

    def __post_init__(self) -> None:
        for key in ("resolution", "noise"):
            v = float(getattr(self, key))
            if not np.isfinite(v) or v < 0.0:
                raise AcsInputError(f"encoder {key} must be >= 0, got {v}")


@dataclass(frozen=True, kw_only=True)
class SensorSuite:
    """The sensors of a run; ``None`` = perfect."""

    star_tracker: StarTracker | None = None
    gyro: Gyro | None = None
    encoder: HingeEncoder | None = None

    @property
    def latency(self) -> float:
        return 0.0 if self.star_tracker is None else self.star_tracker.latency


class SensorModel:
    """Run-time state of a :class:`SensorSuite` (noise drawn up front, gyro bias, held
    star-tracker output)."""

    def __init__(
        self, suite: SensorSuite, *, dt: float, n_samples: int, n_hinges: int, seed: int
    ) -> None:
        self.suite = suite
        self.dt = dt
        streams = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(4)]
        st, gy = suite.star_tracker, suite.gyro
        self.every = 1
        if st is not None and st.rate_hz is not None:
            ratio = 1.0 / (st.rate_hz * dt)
            self.every = int(round(ratio))
            if self.every < 1 or abs(ratio - self.every) > 1e-9 * ratio:
                raise AcsInputError(
                    f"star tracker rate_hz = {st.rate_hz} must divide the controller rate "
                    f"{1.0 / dt:g} Hz (a whole number of samples per output)"
                )
        self._st_noise = (
            from_rotvec(streams[0].standard_normal((n_samples, 3)) * st.noise)
            if st is not None
            else None
        )  # noise rotations as quaternions
        if gy is not None:
            self._arw = streams[1].standard_normal((n_samples, 3)) * (gy.arw / np.sqrt(dt))
            steps = streams[2].standard_normal((n_samples, 3)) * (gy.rrw * np.sqrt(dt))
            self._bias = gy.bias + np.vstack([np.zeros((1, 3)), np.cumsum(steps[:-1], axis=0)])
        enc = suite.encoder
        self._enc = (
            streams[3].standard_normal((n_samples, n_hinges)) * enc.noise
            if enc is not None
            else None
        )
        self._q_held: FloatArray | None = None

    def tables(self) -> dict[str, FloatArray | None]:
        """The pregenerated noise of the run (per sample): star-tracker noise quaternions
        ``st_q``, gyro bias ``bias`` and white rate noise ``arw``, encoder noise ``enc``
        (``None`` for a sensor left out); for the fused loop (:mod:`acs.verify.fused`)."""
        gy = self.suite.gyro is not None
        return {
            "st_q": self._st_noise,
            "bias": self._bias if gy else None,
            "arw": self._arw if gy else None,
            "enc": self._enc,
        }

    def star_tracker(self, k: int, q_delayed: FloatArray) -> tuple[FloatArray, bool]:
        """Star-tracker output at sample ``k`` from the (latency-delayed) true attitude."""
        if self._st_noise is None:
            return q_delayed, True
        new = k % self.every == 0 or self._q_held is None
        if new:
            self._q_held = qmul4(q_delayed, self._st_noise[k])
        return self._q_held, new

    def gyro(self, k: int, omega: FloatArray) -> FloatArray:
        gy = self.suite.gyro
        if gy is None:
            return omega
        return (1.0 + gy.scale_factor) * omega + self._bias[k] + self._arw[k]

    def gyro_biases(self, n: int) -> FloatArray:
        """The gyro bias at samples ``0 .. n-1``, shape (n, 3)."""
        return np.zeros((n, 3)) if self.suite.gyro is None else self._bias[:n].copy()

    def encoder(self, k: int, phi: FloatArray) -> FloatArray:
        enc = self.suite.encoder
        if enc is None or phi.size == 0:
            return phi
        out = phi + self._enc[k]
        if enc.resolution > 0.0:
            out = enc.resolution * np.round(out / enc.resolution)
        return out
