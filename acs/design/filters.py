"""Second-order filter sections: notches, roll-off low-passes, cascades, and their discrete forms.

Continuous sections are biquads ``H(s) = (n2 s^2 + n1 s + n0) / (s^2 + a1 s + a0)``.

Notch (centre ``w0 = 2 pi freq_hz``, zero damping ``zeta_z``, pole damping ``zeta_p``)::

    N(s) = (s^2 + 2 zeta_z w0 s + w0^2) / (s^2 + 2 zeta_p w0 s + w0^2)

* gain at the centre ``|N(j w0)| = zeta_z / zeta_p``; ``depth_db = -20 log10(zeta_z/zeta_p)``
  is the attenuation there (a positive number of dB; ``zeta_z = 0`` is an infinitely deep
  notch);
* with ``u(w) = (w0^2 - w^2) / (2 w0 w)`` the gain is ``|N|^2 = (u^2 + zeta_z^2) /
  (u^2 + zeta_p^2)``; the two frequencies with the same ``|u|`` have product ``w0^2`` and
  difference ``2 w0 |u|``. So the band where the attenuation exceeds ``g`` dB is
  geometrically centred on ``w0`` with width ``2 w0 u_g``, ``u_g^2 = zeta_p^2 (G^2 - r^2) /
  (1 - G^2)`` (``G = 10^(-g/20)``, ``r = zeta_z/zeta_p``);
* width by quality factor ``Q``: the -3 dB points are ``w0 / Q`` apart, which gives
  ``zeta_p = 1 / (2 Q sqrt(1 - 2 r^2))`` (``scipy.signal.iirnotch``'s definition when the
  notch is infinitely deep, ``r = 0``);
* phase ``arg N(jw) = atan2(2 zeta_z w0 w, w0^2 - w^2) - atan2(2 zeta_p w0 w, w0^2 - w^2)``:
  a lag below the centre, a lead above it, zero far from it.

Roll-off: ``L(s) = w_r^2 / (s^2 + 2 zeta w_r s + w_r^2)``; :func:`butterworth_rolloff` gives
the sections of an even-order Butterworth low-pass.

Discretisation: Tustin (bilinear) with prewarping, ``s = c (z - 1)/(z + 1)``,
``c = w_p / tan(w_p T / 2)``, each section prewarped at its own characteristic frequency
(the notch centre, the roll-off corner), so the discrete response equals the continuous one
exactly there. A section whose frequency is not below the Nyquist frequency is an error.

References
----------
.. [1] S. J. Orfanidis, *Introduction to Signal Processing*, Prentice Hall, 1996, §11.3
   (the digital notch of ``scipy.signal.iirnotch`` as the bilinear image of an analog one).
.. [2] G. F. Franklin, J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*,
   3rd ed., 1998, §6.3 (Tustin with prewarping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from acs.design.errors import DesignError

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = [
    "Biquad",
    "DiscreteBiquad",
    "FilterChain",
    "LowPass",
    "Notch",
    "butterworth_rolloff",
]


def _finite_positive(value: float, what: str) -> float:
    v = float(value)
    if not math.isfinite(v) or v <= 0.0:
        raise DesignError(f"{what} must be > 0, got {value}")
    return v


@dataclass(frozen=True, kw_only=True)
class Biquad:
    """A continuous section ``(n2 s^2 + n1 s + n0) / (s^2 + a1 s + a0)``.

    Attributes
    ----------
    num : (3,) float
        ``(n2, n1, n0)``.
    den : (3,) float
        ``(1, a1, a0)`` (monic), ``a0 > 0``, ``a1 > 0`` (stable).
    prewarp_hz : float
        Frequency (Hz) where the Tustin image matches this section exactly.
    label : str
        What the section is, for summaries (e.g. ``"notch 0.835 Hz"``).
    """

    num: tuple[float, float, float]
    den: tuple[float, float, float]
    prewarp_hz: float
    label: str = ""

    def __post_init__(self) -> None:
        if len(self.num) != 3 or len(self.den) != 3:
            raise DesignError(f"biquad {self.label!r}: num and den need 3 coefficients")
        if not all(math.isfinite(float(c)) for c in (*self.num, *self.den)):
            raise DesignError(f"biquad {self.label!r}: coefficients must be finite")
        if self.den[0] != 1.0 or self.den[1] <= 0.0 or self.den[2] <= 0.0:
            raise DesignError(
                f"biquad {self.label!r}: denominator must be monic and stable, got {self.den}"
            )
        _finite_positive(self.prewarp_hz, f"biquad {self.label!r}: prewarp_hz")

    def response(self, freq_hz: ArrayLike) -> ComplexArray:
        """Frequency response at ``freq_hz`` (Hz)."""
        s = 2j * np.pi * np.asarray(freq_hz, dtype=float)
        n2, n1, n0 = self.num
        _, a1, a0 = self.den
        return (n2 * s**2 + n1 * s + n0) / (s**2 + a1 * s + a0)

    def discretise(self, dt: float) -> DiscreteBiquad:
        """Tustin image prewarped at :attr:`prewarp_hz` (see the module docstring)."""
        dt = _finite_positive(dt, "sample period dt")
        nyquist = 0.5 / dt
        if self.prewarp_hz >= nyquist:
            raise DesignError(
                f"{self.label or 'filter'}: frequency {self.prewarp_hz:g} Hz is not below the "
                f"Nyquist frequency {nyquist:g} Hz of the {1 / dt:g} Hz sample rate"
            )
        wp = 2.0 * np.pi * self.prewarp_hz
        c = wp / math.tan(wp * dt / 2.0)

        def image(p: tuple[float, float, float]) -> FloatArray:
            p2, p1, p0 = p
            return np.array(
                [p2 * c * c + p1 * c + p0, 2.0 * (p0 - p2 * c * c), p2 * c * c - p1 * c + p0]
            )

        b, a = image(self.num), image(self.den)
        return DiscreteBiquad(b=tuple(b / a[0]), a=tuple(a / a[0]), dt=dt, label=self.label)

    def state_space(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Controllable canonical realisation ``(A, B, C, D)``."""
        return _biquad_ss(self.num, self.den)


@dataclass(frozen=True, kw_only=True)
class DiscreteBiquad:
    """A discrete section ``(b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)``."""

    b: tuple[float, float, float]
    a: tuple[float, float, float]
    dt: float
    label: str = ""

    def response(self, freq_hz: ArrayLike) -> ComplexArray:
        """Frequency response at ``freq_hz`` (Hz), ``z = exp(j w dt)``."""
        zi = np.exp(-2j * np.pi * np.asarray(freq_hz, dtype=float) * self.dt)
        b0, b1, b2 = self.b
        _, a1, a2 = self.a
        return np.asarray((b0 + b1 * zi + b2 * zi**2) / (1.0 + a1 * zi + a2 * zi**2), complex)

    def state_space(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Controllable canonical realisation ``(A, B, C, D)`` in ``z``."""
        b0, b1, b2 = self.b
        _, a1, a2 = self.a
        # (b0 z^2 + b1 z + b2) / (z^2 + a1 z + a2)
        return _biquad_ss((b0, b1, b2), (1.0, a1, a2))


def _biquad_ss(
    num: Sequence[float], den: Sequence[float]
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    n2, n1, n0 = (float(v) for v in num)
    _, a1, a0 = (float(v) for v in den)
    d = n2
    A = np.array([[0.0, 1.0], [-a0, -a1]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[n0 - d * a0, n1 - d * a1]])
    D = np.array([[d]])
    return A, B, C, D


@dataclass(frozen=True, kw_only=True)
class Notch:
    """Second-order notch ``(s^2 + 2 zeta_z w0 s + w0^2) / (s^2 + 2 zeta_p w0 s + w0^2)``,
    ``w0 = 2 pi freq_hz``, with ``0 <= zeta_z < zeta_p``: gain ``zeta_z / zeta_p`` at the
    centre, unity far from it (band and phase formulas in the module docstring).

    Build it with :meth:`from_q`, :meth:`from_damping` or :meth:`for_band`.
    """

    freq_hz: float
    zeta_z: float
    zeta_p: float
    label: str = ""

    def __post_init__(self) -> None:
        f = float(self.freq_hz)
        if not math.isfinite(f) or f <= 0.0:
            raise DesignError(f"notch {self.label!r}: freq_hz must be > 0, got {self.freq_hz}")
        zz, zp = float(self.zeta_z), float(self.zeta_p)
        if not (math.isfinite(zz) and math.isfinite(zp)) or zz < 0.0 or zp <= 0.0:
            raise DesignError(
                f"notch {self.label!r} at {f:g} Hz: need zeta_z >= 0 and zeta_p > 0, got "
                f"zeta_z = {self.zeta_z}, zeta_p = {self.zeta_p}"
            )
        if zz >= zp:
            raise DesignError(
                f"notch {self.label!r} at {f:g} Hz: zeta_z ({zz:g}) must be < zeta_p ({zp:g}) "
                f"for attenuation at the centre"
            )

    # -- constructors ----------------------------------------------------------------------

    @classmethod
    def from_damping(
        cls, freq_hz: float, *, zeta_z: float, zeta_p: float, label: str = ""
    ) -> Notch:
        """The damping pair directly (``depth_db = -20 log10(zeta_z / zeta_p)``)."""
        return cls(freq_hz=freq_hz, zeta_z=zeta_z, zeta_p=zeta_p, label=label)

    @classmethod
    def from_q(cls, freq_hz: float, *, depth_db: float, q: float, label: str = "") -> Notch:
        """Depth (dB of attenuation at the centre, > 3 or ``inf``) and quality factor ``Q``:
        the -3 dB points are ``freq_hz / Q`` apart (geometrically centred)."""
        depth = float(depth_db)
        if not depth > 3.0103:  # also rejects nan
            raise DesignError(
                f"notch {label!r} at {freq_hz:g} Hz: with a Q width the depth must exceed 3 dB "
                f"(the -3 dB points must exist), got depth_db = {depth_db}"
            )
        q = _finite_positive(q, f"notch {label!r}: q")
        r = 0.0 if math.isinf(depth) else 10.0 ** (-depth / 20.0)
        zeta_p = 1.0 / (2.0 * q * math.sqrt(1.0 - 2.0 * r * r))
        return cls(freq_hz=freq_hz, zeta_z=r * zeta_p, zeta_p=zeta_p, label=label)

    @classmethod
    def for_band(
        cls,
        f_lo_hz: float,
        f_hi_hz: float,
        *,
        depth_db: float,
        edge_attenuation_db: float,
        label: str = "",
    ) -> Notch:
        """The notch centred (geometrically) on ``[f_lo, f_hi]`` that attenuates by
        ``depth_db`` at the centre and by exactly ``edge_attenuation_db`` at both edges
        (so by at least that over the whole band)."""
        f_lo = _finite_positive(f_lo_hz, f"notch {label!r}: band lower edge")
        f_hi = _finite_positive(f_hi_hz, f"notch {label!r}: band upper edge")
        if f_hi <= f_lo:
            raise DesignError(f"notch {label!r}: band [{f_lo:g}, {f_hi:g}] Hz is empty")
        depth, edge = float(depth_db), float(edge_attenuation_db)
        if not (0.0 < edge < depth):
            raise DesignError(
                f"notch {label!r}: need 0 < edge_attenuation_db < depth_db, got "
                f"{edge_attenuation_db} and {depth_db}"
            )
        f0 = math.sqrt(f_lo * f_hi)
        u = (f0 * f0 - f_lo * f_lo) / (2.0 * f0 * f_lo)
        r = 0.0 if math.isinf(depth) else 10.0 ** (-depth / 20.0)
        G = 10.0 ** (-edge / 20.0)
        zeta_p = u * math.sqrt((1.0 - G * G) / (G * G - r * r))
        return cls(freq_hz=f0, zeta_z=r * zeta_p, zeta_p=zeta_p, label=label)

    # -- properties ------------------------------------------------------------------------

    @property
    def omega0(self) -> float:
        """Centre frequency (rad/s)."""
        return 2.0 * np.pi * self.freq_hz

    @property
    def depth_db(self) -> float:
        """Attenuation at the centre (dB, positive; ``inf`` for ``zeta_z = 0``)."""
        return math.inf if self.zeta_z == 0.0 else -20.0 * math.log10(self.zeta_z / self.zeta_p)

    def band_hz(self, attenuation_db: float) -> tuple[float, float]:
        """The frequencies (Hz) where the attenuation equals ``attenuation_db`` (in
        ``(0, depth_db)``); it is larger in between."""
        g = float(attenuation_db)
        if not 0.0 < g < self.depth_db:
            raise DesignError(
                f"notch at {self.freq_hz:g} Hz: attenuation {g} dB is outside (0, "
                f"{self.depth_db:g})"
            )
        G, r = 10.0 ** (-g / 20.0), self.zeta_z / self.zeta_p
        u = self.zeta_p * math.sqrt((G * G - r * r) / (1.0 - G * G))
        f0 = self.freq_hz
        # w / w0 = sqrt(1 + u^2) -+ u
        return f0 * (math.sqrt(1.0 + u * u) - u), f0 * (math.sqrt(1.0 + u * u) + u)

    @property
    def q(self) -> float:
        """Quality factor: centre frequency over the -3 dB bandwidth (``nan`` if the notch
        is shallower than 3 dB)."""
        if self.depth_db <= 10.0 * math.log10(2.0):
            return math.nan
        lo, hi = self.band_hz(10.0 * math.log10(2.0))
        return self.freq_hz / (hi - lo)

    def biquad(self) -> Biquad:
        w0 = self.omega0
        return Biquad(
            num=(1.0, 2.0 * self.zeta_z * w0, w0 * w0),
            den=(1.0, 2.0 * self.zeta_p * w0, w0 * w0),
            prewarp_hz=self.freq_hz,
            label=self.label or f"notch {self.freq_hz:.4g} Hz",
        )

    def response(self, freq_hz: ArrayLike) -> ComplexArray:
        return self.biquad().response(freq_hz)

    def phase_deg(self, freq_hz: ArrayLike) -> FloatArray:
        """Phase (deg) by the closed form of the module docstring (no unwrapping needed)."""
        w = 2.0 * np.pi * np.asarray(freq_hz, dtype=float)
        w0 = self.omega0
        re = w0 * w0 - w * w
        return np.rad2deg(
            np.arctan2(2 * self.zeta_z * w0 * w, re) - np.arctan2(2 * self.zeta_p * w0 * w, re)
        )

    def to_dict(self) -> dict[str, object]:
        return {
            "type": "notch",
            "label": self.label,
            "freq_hz": self.freq_hz,
            "zeta_z": self.zeta_z,
            "zeta_p": self.zeta_p,
            "depth_db": self.depth_db,
            "q": self.q,
        }


@dataclass(frozen=True, kw_only=True)
class LowPass:
    """Second-order low-pass ``w_r^2 / (s^2 + 2 zeta w_r s + w_r^2)`` (unit DC gain)."""

    freq_hz: float
    zeta: float = math.sqrt(0.5)
    label: str = ""

    def __post_init__(self) -> None:
        _finite_positive(self.freq_hz, f"low-pass {self.label!r}: freq_hz")
        _finite_positive(self.zeta, f"low-pass {self.label!r}: zeta")

    def biquad(self) -> Biquad:
        w = 2.0 * np.pi * self.freq_hz
        return Biquad(
            num=(0.0, 0.0, w * w),
            den=(1.0, 2.0 * self.zeta * w, w * w),
            prewarp_hz=self.freq_hz,
            label=self.label or f"low-pass {self.freq_hz:.4g} Hz",
        )

    def response(self, freq_hz: ArrayLike) -> ComplexArray:
        return self.biquad().response(freq_hz)

    def to_dict(self) -> dict[str, object]:
        return {"type": "low_pass", "label": self.label, "freq_hz": self.freq_hz, "zeta": self.zeta}


def butterworth_rolloff(freq_hz: float, *, order: int = 2) -> tuple[LowPass, ...]:
    """Sections of an even-order Butterworth low-pass with corner ``freq_hz`` (-3 dB)."""
    if order < 2 or order % 2:
        raise DesignError(f"roll-off order must be an even integer >= 2, got {order}")
    n = order // 2
    return tuple(
        LowPass(
            freq_hz=freq_hz,
            zeta=math.sin((2 * k - 1) * math.pi / (2 * order)),
            label=f"roll-off {freq_hz:.4g} Hz ({k}/{n})",
        )
        for k in range(1, n + 1)
    )


Section = Notch | LowPass


@dataclass(frozen=True, kw_only=True)
class FilterChain:
    """A cascade of sections (SISO). Empty chain = unity."""

    sections: tuple[Section, ...] = field(default_factory=tuple)

    def biquads(self) -> tuple[Biquad, ...]:
        return tuple(s.biquad() for s in self.sections)

    @property
    def notches(self) -> tuple[Notch, ...]:
        return tuple(s for s in self.sections if isinstance(s, Notch))

    def response(self, freq_hz: ArrayLike) -> ComplexArray:
        f = np.asarray(freq_hz, dtype=float)
        out = np.ones(f.shape, dtype=complex)
        for b in self.biquads():
            out = out * b.response(f)
        return out

    def discrete_response(self, freq_hz: ArrayLike, dt: float) -> ComplexArray:
        f = np.asarray(freq_hz, dtype=float)
        out = np.ones(f.shape, dtype=complex)
        for b in self.biquads():
            out = out * b.discretise(dt).response(f)
        return out

    def state_space(
        self, *, dt: float | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(A, B, C, D)`` of the cascade: continuous (``dt=None``) or the per-section
        prewarped Tustin image (``dt`` in s)."""
        parts = [
            (b.state_space() if dt is None else b.discretise(dt).state_space())
            for b in self.biquads()
        ]
        return series(parts)

    def to_ss(self, *, dt: float | None = None, name: str = "filter") -> ct.StateSpace:
        A, B, C, D = self.state_space(dt=dt)
        return ct.ss(A, B, C, D, dt=0 if dt is None else dt, name=name)

    def as_list(self) -> list[dict[str, object]]:
        return [s.to_dict() for s in self.sections]


def series(
    parts: Sequence[tuple[FloatArray, FloatArray, FloatArray, FloatArray]],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Series connection of SISO realisations, first part first (``y = H_n ... H_1 u``)."""
    A = np.zeros((0, 0))
    B = np.zeros((0, 1))
    C = np.zeros((1, 0))
    D = np.ones((1, 1))
    for A2, B2, C2, D2 in parts:
        n1, n2 = A.shape[0], A2.shape[0]
        A = np.block([[A, np.zeros((n1, n2))], [B2 @ C, A2]])
        B = np.vstack([B, B2 @ D])
        C = np.hstack([D2 @ C, C2])
        D = D2 @ D
    return A, B, C, D
