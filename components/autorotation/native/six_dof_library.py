"""The compiled six-degree-of-freedom descent as a shared library: generated, compiled on first use, cached.

:func:`build` writes the translation-only kernel (:func:`.codegen.write_kernel`: its atmosphere and
wind functions, tables, ``ar_rk45.h``), the 6-DOF's generated C (:mod:`.six_dof_codegen`) and the
hand-written machinery of ``native/c6/`` (``ar_six_dof.c``: environment, inflow fixed point,
Dormand-Prince 5(4) with dense output, events, phases; ``ar_six_dof_ros.c``: the ROS34PW2 step of
the flap dynamics) and compiles them into one library (:func:`.library.compile_library`, the
translation-only kernel's compile step) in the cache of :mod:`.library` (``$AUTOROTATION_CACHE``),
in a folder named ``six-dof-<digest>-<cpu>``:
the digest of every source (the kernel's :func:`.codegen.source_digest`, the 6-DOF model and the C
here) and of the configuration baked into the generated loops (n_sections, n_psi, the polar's grid),
so one library serves every design and scenario of that configuration; the CPU key and build
variants (``-O3 -march=native`` first, ``-O2`` fallback) are :mod:`.library`'s.  Without a C compiler
:class:`~.library.NativeUnavailable` is raised with a one-line reason.
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import shutil
import threading
from pathlib import Path

import numpy as np

from . import codegen, library, six_dof_codegen
from .library import NativeUnavailable

C6_DIR = Path(__file__).resolve().parent / "c6"
LIB_NAME = "libautorotation_six_dof" + library.LIB_NAME[len("libautorotation_native"):]
MAX_STATES, STEP_WIDTH, SEG_WIDTH = 20, 102, 8   # ar_six_dof.h
KINDS = {"rigid": 0, "quasi-steady": 1, "dynamic": 2}   # SDX_RIGID / SDX_QS / SDX_DYN
ENDS = ("ground", "tilt", "stopped", "spun_up", "flare", "failed", "t_max")   # SDX_END_*
_D, _I, _L, _P = ctypes.c_double, ctypes.c_int, ctypes.c_long, ctypes.POINTER(ctypes.c_double)


class ArSixDofConfig(ctypes.Structure):
    """Mirror of ``ArSixDofConfig`` in ar_six_dof.h."""

    _fields_ = [("flap", _I), ("atmosphere", _I), ("temperature_offset", _D), ("wind_kind", _I),
                ("wind_p", _D * 6), ("wind_n", _I), ("wind_table", _P), ("rtol", _D), ("atol", _D),
                ("t_max", _D), ("max_steps", _L), ("max_tilt_deg", _D), ("spin_up_ratio", _D), ("flare", _I),
                ("h_flare", _D), ("theta_flare", _D)]


class ArSixDofResult(ctypes.Structure):
    """Mirror of ``ArSixDofResult`` in ar_six_dof.h."""

    _fields_ = [("status", _I), ("message", ctypes.c_char * 256), ("end", _I), ("n_segments", _I),
                ("segments", _P), ("n_steps", _L), ("steps", _P), ("t_end", _D), ("y_end", _D * MAX_STATES),
                ("spin_up_time", _D), ("flare_time", _D), ("n_rhs", _L), ("n_rejected", _L),
                ("n_residuals", _L)]


@functools.lru_cache(maxsize=None)
def _sources_digest() -> str:
    """Digest of the sources (read once per process: ~70 ms)."""
    sim = Path(__file__).resolve().parents[1] / "simulation"
    h = hashlib.sha256(codegen.source_digest().encode())
    for f in sorted(C6_DIR.glob("*")) + [sim / "six_dof.py"]:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def source_digest(model) -> str:
    """Digest of the sources and of the configuration (n_sections, n_psi, polar grid) of ``model``."""
    polar = model.rotor.polar
    h = hashlib.sha256(_sources_digest().encode())
    h.update(f"{model.x_sec.size}/{model.n_psi}".encode())
    h.update(np.ascontiguousarray(polar.alpha_deg, dtype=float).tobytes())
    h.update(np.ascontiguousarray(polar.log10_re, dtype=float).tobytes())
    return h.hexdigest()[:16]


_build_lock = threading.Lock()
BUILD_LOG = "BUILD"   # the folder's record (library.compile_library): variant, command, generated C size (bytes), seconds


def build(model, directory: Path | None = None) -> Path:
    """Write and compile the library for ``model``'s configuration (cached); returns its folder."""
    portable = library.variants()[0][0] == "portable"
    target = (Path(directory) if directory is not None else library.cache_root()
              / f"six-dof-{source_digest(model)}-{library._cpu_key()}{'-portable' if portable else ''}")
    if (target / LIB_NAME).is_file():
        return target
    if library.find_compiler() is None:
        raise NativeUnavailable("no C compiler found (set $CC or install gcc)")

    def write(tmp):
        codegen.write_kernel(tmp)
        six_dof_codegen.write(tmp, model)
        for f in C6_DIR.glob("*.[ch]"):
            shutil.copyfile(f, tmp / f.name)

    def record(tmp, t_gen, t_compile):
        return (f"generated_c_bytes {(tmp / 'ar_six_dof_generated.c').stat().st_size}\n"
                f"generate_s {t_gen:.2f}\ncompile_s {t_compile:.2f}\n")
    with _build_lock:
        if (target / LIB_NAME).is_file():
            return target
        return library.compile_library(target, LIB_NAME, write, "6-DOF kernel", ".build-six-dof-", record)


class SixDofKernel:
    """One loaded library with one context (tables, work areas): one per thread."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.lib = lib = ctypes.CDLL(str(self.folder / LIB_NAME))
        lib.ar_six_dof_new.restype = ctypes.c_void_p
        lib.ar_six_dof_new.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
        lib.ar_six_dof_free.argtypes = [ctypes.c_void_p]
        lib.ar_six_dof_set_model.argtypes = [ctypes.c_void_p, _P, _P, _P, _P, ctypes.POINTER(ArSixDofConfig)]
        lib.ar_six_dof_rates.argtypes = [ctypes.c_void_p, _I, _P, _P, _P, _P]
        lib.ar_six_dof_outputs.argtypes = [ctypes.c_void_p, _I, _P, _P]
        lib.ar_six_dof_descent.argtypes = [ctypes.c_void_p, _P, _D, ctypes.POINTER(ArSixDofResult)]
        lib.ar_six_dof_result_free.argtypes = [ctypes.POINTER(ArSixDofResult)]
        err = ctypes.create_string_buffer(512)
        self._ctx = lib.ar_six_dof_new(str(self.folder).encode(), err, 512)
        if not self._ctx:
            raise NativeUnavailable(err.value.decode())
        self._keep = None

    def __del__(self):
        ctx, self._ctx = getattr(self, "_ctx", None), None
        if ctx:
            self.lib.ar_six_dof_free(ctx)

    def set_model(self, p, x, tw, polar, config: ArSixDofConfig | None = None):
        """The model's arrays (kept alive here) and the descent's configuration."""
        arrays = [np.ascontiguousarray(a, dtype=float) for a in (p, x, tw, polar)]
        self._keep = (arrays, config)
        self.lib.ar_six_dof_set_model(self._ctx, *(a.ctypes.data_as(_P) for a in arrays),
                                      ctypes.byref(config) if config is not None else None)

    def rates(self, kind, s):
        """(xdot, v_i, env) at state s with flap ``kind`` (:data:`KINDS`)."""
        s = np.ascontiguousarray(s, dtype=float)
        xdot, env, vi = np.empty(s.size), np.empty(len(six_dof_codegen.ENV_NAMES)), _D()
        if self.lib.ar_six_dof_rates(self._ctx, KINDS[kind], s.ctypes.data_as(_P), xdot.ctypes.data_as(_P),
                                     ctypes.byref(vi), env.ctypes.data_as(_P)):
            raise ValueError("the 6-DOF rates failed at this state")
        return xdot, vi.value, env

    def outputs(self, kind, s) -> dict:
        s = np.ascontiguousarray(s, dtype=float)
        out = np.empty(len(six_dof_codegen.OUTPUT_KEYS))
        if self.lib.ar_six_dof_outputs(self._ctx, KINDS[kind], s.ctypes.data_as(_P), out.ctypes.data_as(_P)):
            raise ValueError("the 6-DOF outputs failed at this state")
        return dict(zip(six_dof_codegen.OUTPUT_KEYS, out.tolist()))

    def descent(self, s0, t0) -> dict:
        """Run ar_six_dof_descent from the 14-state s0 at t0; the result as numpy arrays."""
        r = ArSixDofResult()
        s0 = np.ascontiguousarray(s0, dtype=float)[:14]
        self.lib.ar_six_dof_descent(self._ctx, s0.ctypes.data_as(_P), float(t0), ctypes.byref(r))
        try:
            if r.status:
                raise RuntimeError(r.message.decode())
            segs = np.ctypeslib.as_array(r.segments, (r.n_segments, SEG_WIDTH)).copy()
            steps = np.ctypeslib.as_array(r.steps, (r.n_steps, STEP_WIDTH)).copy() if r.n_steps else \
                np.empty((0, STEP_WIDTH))
            return dict(segments=segs, steps=steps, end=ENDS[r.end], t_end=r.t_end, y_end=np.array(r.y_end[:]),
                        spin_up_time=r.spin_up_time, flare_time=r.flare_time, n_rhs=r.n_rhs,
                        n_rejected=r.n_rejected, n_residuals=r.n_residuals, message=r.message.decode())
        finally:
            self.lib.ar_six_dof_result_free(ctypes.byref(r))


_local = threading.local()


def kernel(model) -> SixDofKernel:
    """This thread's loaded library for ``model``'s configuration (built on first use)."""
    cache = getattr(_local, "kernels", None)
    if cache is None:
        cache = _local.kernels = {}
    key = source_digest(model)
    if key not in cache:
        cache[key] = SixDofKernel(build(model))
    return cache[key]
