"""Software in the loop: compile the generated C controller and fly it through ``ctypes``.

:func:`c_controller` takes the controller ``acs verify`` would fly (a
:class:`~acs.hardware.controller.LinearController`, or an MPC: :func:`c_mpc_controller` with
:mod:`acs.export.mpc_code`), generates its C library (:mod:`acs.export.ccode`), compiles
it with the system C compiler into a shared library and returns a :class:`CController`:
the same signal binding as the Python controller, but every ``step`` is one call of the C
``<p>_step`` (so the simulator never fuses it: the per-sample loop of
:mod:`acs.verify.simulator` runs).

Compiler: ``$CC`` if set, else ``cc``, else ``gcc``; flags :data:`CFLAGS` (ISO C99, every
warning an error, ``-ffp-contract=off``: no fused multiply-add, so the arithmetic is the
IEEE double operations written in the source).
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from acs.errors import AcsInputError
from acs.export.c_literals import c_identifier
from acs.export.ccode import linear_c_library
from acs.hardware.controller import Command, DiscreteController, LinearController, Measurement

__all__ = [
    "CFLAGS",
    "CController",
    "CMpcController",
    "NoCompiler",
    "c_controller",
    "c_mpc_controller",
    "compile_mpc",
    "compile_shared",
    "find_compiler",
]

CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2", "-ffp-contract=off")


class NoCompiler(AcsInputError):
    """No C compiler on this system."""


def find_compiler() -> str | None:
    """Path of the C compiler: ``$CC`` if set, else ``cc`` or ``gcc`` on ``PATH``, or ``None``."""
    env = os.environ.get("CC")
    for cand in ([env] if env else []) + ["cc", "gcc"]:
        path = shutil.which(cand)
        if path:
            return path
    return None


def compile_shared(files: dict[str, str], build_dir: Path, *, stem: str) -> Path:
    """Write ``files`` into ``build_dir`` and compile every ``.c`` into ``lib<stem>.so``."""
    cc = find_compiler()
    if cc is None:
        raise NoCompiler("no C compiler found (set CC, or install cc/gcc) for --controller c")
    build_dir.mkdir(parents=True, exist_ok=True)
    for fname, text in files.items():
        (build_dir / fname).write_text(text, encoding="utf-8")
    sources = [str(build_dir / f) for f in files if f.endswith(".c")]
    lib = build_dir / f"lib{stem}.so"
    cmd = [cc, *CFLAGS, "-fPIC", "-shared", "-o", str(lib), *sources, "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise AcsInputError(
            f"compiling the generated controller failed ({' '.join(cmd)}):\n{proc.stderr}"
        )
    return lib


class CController(LinearController):
    """A :class:`LinearController` whose ``step`` runs the compiled C library.

    ``ss`` stays the Python realisation (for reports and linear analysis); the C state is
    a ``ctypes`` array of ``max(n, 1)`` doubles (the layout of ``<p>_state``).
    """

    _n: int

    def __init__(self, linear: LinearController, library: Path, *, symbol: str) -> None:
        self._n = 0
        super().__init__(linear.ss, name=f"{linear.name}_c", discretisation=linear.discretisation)
        self.library = Path(library)
        self._lib = ctypes.CDLL(str(library))
        dp = ctypes.POINTER(ctypes.c_double)
        self._c_init = getattr(self._lib, f"{symbol}_init")
        self._c_step = getattr(self._lib, f"{symbol}_step")
        self._c_init.argtypes = [ctypes.c_void_p]
        self._c_init.restype = None
        self._c_step.argtypes = [ctypes.c_void_p, dp, dp]
        self._c_step.restype = None
        self._n = int(linear.ss.nstates) if linear.ss is not None else 0
        self._cstate = (ctypes.c_double * max(self._n, 1))()
        self.reset()

    def reset(self) -> None:
        super().reset()
        self._c_init(ctypes.byref(self._cstate))

    def step_vector(self, y: np.ndarray) -> np.ndarray:
        """One C step on the input vector ``y`` (input order); returns a new ``u``."""
        yc = np.ascontiguousarray(y, dtype=np.float64)
        u = np.empty(len(self.output_names))
        dp = ctypes.POINTER(ctypes.c_double)
        self._c_step(ctypes.byref(self._cstate), yc.ctypes.data_as(dp), u.ctypes.data_as(dp))
        return u

    @property
    def state(self) -> np.ndarray:
        return np.array(self._cstate[: self._n], dtype=float)


def c_controller(
    controller: object, *, build_dir: Path | None = None, delay_s: float = 0.0
) -> CController | CMpcController:
    """The C twin of ``controller`` (module docstring; an MPC: :func:`c_mpc_controller`).
    ``build_dir``: where the sources and the library are kept (default: a temporary folder,
    removed once the library is loaded)."""
    from acs.design.mpc import MpcController

    if isinstance(controller, MpcController):
        return c_mpc_controller(controller, build_dir=build_dir)  # type: ignore[return-value]
    if not isinstance(controller, LinearController):
        raise AcsInputError(
            f"--controller c: no C code for the controller "
            f"{getattr(controller, 'name', controller)!r} ({type(controller).__name__})"
        )
    ss = controller.ss
    assert ss is not None  # a LinearController always has its StateSpace
    name = c_identifier(controller.name).lower()
    files = linear_c_library(
        name,
        A=np.asarray(ss.A),
        B=np.asarray(ss.B),
        C=np.asarray(ss.C),
        D=np.asarray(ss.D),
        inputs=tuple(ss.input_labels),
        outputs=tuple(ss.output_labels),
        dt=float(ss.dt),
        delay_s=delay_s,
    )
    if build_dir is not None:
        lib = compile_shared(files, Path(build_dir), stem=name)
        return CController(controller, lib, symbol=name)
    # A loaded shared library stays mapped after its file is removed (POSIX).
    with tempfile.TemporaryDirectory(prefix=f"acs-sil-{name}-") as tmp:
        lib = compile_shared(files, Path(tmp), stem=name)
        return CController(controller, lib, symbol=name)


def _run(cmd: list[str]) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if proc.returncode != 0:
        raise AcsInputError(f"compiling the generated MPC failed ({' '.join(cmd)}):\n{proc.stderr}")


def compile_mpc(design: object, name: str, build_dir: Path) -> Path:
    """Generate (:mod:`acs.export.mpc_code`) and compile the MPC library into
    ``build_dir/lib<name>.so``: the law with :data:`CFLAGS`, OSQP's sources with ISO C99
    and ``-O2 -ffp-contract=off`` (their warnings are OSQP's)."""
    from acs.export.mpc_code import mpc_c_sources

    cc = find_compiler()
    if cc is None:
        raise NoCompiler("no C compiler found (set CC, or install cc/gcc) for --controller c")
    build_dir.mkdir(parents=True, exist_ok=True)
    sources = mpc_c_sources(design, name, build_dir)  # type: ignore[arg-type]
    osqp_dir = build_dir / "osqp"
    inc = ["-I", str(osqp_dir), "-I", str(osqp_dir / "inc" / "public"),
           "-I", str(osqp_dir / "inc" / "private")]  # fmt: skip
    objs = []
    for i, src in enumerate(sources):
        obj = build_dir / f"{i:02d}_{src.stem}.o"
        flags = list(CFLAGS) if i == 0 else ["-std=c99", "-O2", "-ffp-contract=off"]
        _run([cc, *flags, "-fPIC", *inc, "-c", str(src), "-o", str(obj)])
        objs.append(str(obj))
    lib = build_dir / f"lib{name}.so"
    _run([cc, "-shared", "-o", str(lib), *objs, "-lm"])
    return lib


class CMpcController(DiscreteController):
    """The compiled MPC (:mod:`acs.export.mpc_code`) as a controller: same signals as
    :class:`~acs.design.mpc.MpcController`; ``last_status`` is ``(OSQP status_val,
    iterations, fallback)`` of the last step."""

    def __init__(self, design: object, library: Path, *, symbol: str, name: str) -> None:
        from acs.export.mpc_code import mpc_inputs

        super().__init__(dt=float(design.dt), name=f"{name}_c")  # type: ignore[attr-defined]
        self.design = design
        self.input_names = mpc_inputs(design)  # type: ignore[arg-type]
        self._lib = ctypes.CDLL(str(library))
        dp = ctypes.POINTER(ctypes.c_double)
        self._c_init = getattr(self._lib, f"{symbol}_init")
        self._c_step = getattr(self._lib, f"{symbol}_step")
        size = int(getattr(self._lib, f"{symbol}_state_size")())
        self._c_init.argtypes = [ctypes.c_void_p]
        self._c_step.argtypes = [ctypes.c_void_p, dp, dp]
        self._cstate = (ctypes.c_char * size)()
        self._idx: np.ndarray | None = None
        self._key: tuple[str, ...] | None = None
        self.reset()

    def reset(self) -> None:
        self._c_init(ctypes.byref(self._cstate))

    def check_signals(self, measurement: tuple[str, ...], commands: tuple[str, ...]) -> None:
        missing = [n for n in self.input_names if n not in measurement]
        if missing:
            raise AcsInputError(
                f"controller {self.name!r}: input(s) {missing} are not measured; available: "
                f"{', '.join(measurement)}"
            )
        self._idx = np.array([measurement.index(n) for n in self.input_names], dtype=int)
        self._key = measurement

    def step_vector(self, y: np.ndarray) -> np.ndarray:
        """One C step on the input vector ``y`` (:func:`acs.export.mpc_code.mpc_inputs` order)."""
        yc = np.ascontiguousarray(y, dtype=np.float64)
        u = np.empty(3)
        dp = ctypes.POINTER(ctypes.c_double)
        self._c_step(ctypes.byref(self._cstate), yc.ctypes.data_as(dp), u.ctypes.data_as(dp))
        return u

    def step(self, measurement: Measurement, t: float) -> Command:
        if self._key is not measurement.names:
            self.check_signals(measurement.names, ())
        return Command(torque=self.step_vector(measurement.y[self._idx]))


def c_mpc_controller(controller: object, *, build_dir: Path | None = None) -> CMpcController:
    """The C twin of an :class:`~acs.design.mpc.MpcController`.

    Generates the MPC's C library (OSQP's code generation included), compiles it with
    :data:`CFLAGS` into ``build_dir`` (a temporary folder when ``None``) and returns a
    controller that steps the compiled code through ``ctypes``.
    """
    design = controller.design  # type: ignore[attr-defined]
    name = c_identifier(controller.name).lower()  # type: ignore[attr-defined]
    if build_dir is not None:
        lib = compile_mpc(design, name, Path(build_dir))
        return CMpcController(design, lib, symbol=name, name=name)
    with tempfile.TemporaryDirectory(prefix=f"acs-sil-{name}-") as tmp:
        lib = compile_mpc(design, name, Path(tmp))
        return CMpcController(design, lib, symbol=name, name=name)
