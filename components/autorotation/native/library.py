"""The native kernel as a shared library for Python: generated, compiled on first use, cached.

``load()`` returns a :class:`NativeKernel`.  The first call in a fresh environment writes the kernel
(:func:`.codegen.write_kernel`) and compiles it with the C compiler (``$CC``, else ``cc``/``gcc``)
into ``$AUTOROTATION_CACHE`` (default ``~/.cache/autorotation``), in a folder named by the digest of
everything it is generated from (:func:`.codegen.source_digest`), so an edit of the physics builds a
new library and an unchanged core reuses the old one (about 1 s to build, 1 ms to load).  The folder
name also carries a digest of this CPU's feature flags: the fast build (:data:`FAST_CFLAGS`) is
compiled for this CPU (``-march=native``) and vectorises the section loop (:mod:`.sections`); if the
compiler refuses it, the portable ``-O2`` build is used (:func:`variants`; its name in the folder's
``BUILD`` file, :func:`build_variant`).  Without a
C compiler :class:`NativeUnavailable` is raised with a one-line reason; callers fall back to numpy.
"""
from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from . import codegen
from .eom_expressions import OUTPUT_INPUTS, RATE_INPUTS, RATE_OUTPUTS
from ..physics.equations import OUTPUT_CHANNELS
from ..physics.rotor import check_blade_tip_loss


class NativeUnavailable(RuntimeError):
    """The native kernel cannot be built or loaded here (no C compiler, or it failed)."""


def cache_root() -> Path:
    env = os.environ.get("AUTOROTATION_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "autorotation"


def find_compiler() -> str | None:
    for cc in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if cc and shutil.which(cc.split()[0]):
            return cc
    return None


LIB_NAME = "libautorotation_native" + (".dll" if sys.platform == "win32" else
                                       ".dylib" if sys.platform == "darwin" else ".so")
CFLAGS = ["-fPIC", "-shared", "-std=c99", "-pthread"]  # every build
PORTABLE_CFLAGS = ["-O2"]  # the portable build (always works)
# the fast build: -O3 and this CPU's instruction set (-march=native), the section loop vectorised
# (-fopenmp-simd, AR_VECTORIZE; -fno-trapping-math lets floor vectorise), with glibc's libmvec
# (AR_LIBMVEC, -lmvec) for its atan2 and log on x86-64 Linux.  None of these changes a result:
# -ffp-contract=off keeps a * b + c two roundings (no FMA), -fno-math-errno only drops errno;
# libmvec's atan2 and log differ from libm's by a few ulp (ar_sections.c).
FAST_CFLAGS = ["-O3", "-march=native", "-fno-math-errno", "-fno-trapping-math", "-ffp-contract=off",
               "-fno-semantic-interposition", "-fopenmp-simd", "-DAR_VECTORIZE"]
# -z defs: a libmvec without the vector atan2 (glibc < 2.35) fails the link, not the first load
LIBMVEC = (["-DAR_LIBMVEC"], ["-lmvec", "-Wl,-z,defs"])


def variants() -> list[tuple[str, list[str], list[str]]]:
    """The builds tried in order, (name, compile flags beyond CFLAGS, extra libraries); $AUTOROTATION_BUILD
    = "portable" keeps to the portable one."""
    portable = ("portable", PORTABLE_CFLAGS, [])
    if os.environ.get("AUTOROTATION_BUILD", "").lower() == "portable":
        return [portable]
    out = []
    if sys.platform.startswith("linux") and platform.machine() in ("x86_64", "AMD64"):
        out.append(("fast-libmvec", FAST_CFLAGS + LIBMVEC[0], LIBMVEC[1]))
    out.append(("fast", FAST_CFLAGS, []))
    return out + [portable]


def _cpu_key() -> str:
    """What -march=native compiles for: the machine and its CPU's feature flags (so that a cache
    shared between machines never hands a library to a CPU that lacks its instructions)."""
    key = platform.machine() + platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            key += next((line for line in f if line.startswith(("flags", "Features"))), "")
    except OSError:
        pass
    return hashlib.sha256(key.encode()).hexdigest()[:8]


def build(directory: Path | None = None) -> Path:
    """Write and compile the kernel into ``directory`` (default: the cache, keyed by the sources'
    digest and this CPU); returns its folder.  The first of :func:`variants` that compiles is kept
    (its name in the folder's BUILD file)."""
    target = (Path(directory) if directory is not None else
              cache_root() / f"native-{codegen.source_digest()}-{_cpu_key()}"
                             f"{'-portable' if variants()[0][0] == 'portable' else ''}")
    if (target / LIB_NAME).is_file():
        return target
    return compile_library(target, LIB_NAME, codegen.write_kernel, "native kernel")


def compile_library(target: Path, lib_name: str, write, what: str, prefix: str = ".build-", record=None) -> Path:
    """The compile step of :func:`build` and of :func:`autorotation.native.six_dof_library.build`:
    ``write(folder)`` writes the sources into a fresh folder beside ``target``, every ``.c`` there is
    compiled into ``lib_name`` by the first of :func:`variants` that compiles, the folder's BUILD file
    records the variant and the command (then ``record(folder, generate_s, compile_s)``'s lines, if
    given), and the folder is renamed to ``target`` (atomic: concurrent first uses race harmlessly).
    NativeUnavailable without a compiler or when no variant compiles (``what`` names the library)."""
    cc = find_compiler()
    if cc is None:
        raise NativeUnavailable("no C compiler found (set $CC or install gcc); using the numpy path")
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=prefix, dir=target.parent))
    try:
        t0 = time.perf_counter()
        write(tmp)
        t_gen = time.perf_counter() - t0
        sources = sorted(str(f) for f in tmp.glob("*.c"))
        for name, flags, libs in variants():
            cmd = cc.split() + CFLAGS + flags + ["-o", str(tmp / lib_name)] + sources + libs + ["-lm"]
            proc = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp)
            if proc.returncode == 0:
                extra = record(tmp, t_gen, time.perf_counter() - t0 - t_gen) if record else ""
                (tmp / "BUILD").write_text(f"{name}\n{' '.join(cc.split() + CFLAGS + flags + libs)}\n{extra}")
                break
        else:
            raise NativeUnavailable(f"compiling the {what} failed ({' '.join(cmd[:2])} ...): "
                                    f"{proc.stderr.strip().splitlines()[-1] if proc.stderr else ''}")
        try:
            tmp.rename(target)
        except OSError:
            if not (target / lib_name).is_file():
                raise
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target


def build_variant(folder: Path) -> str:
    """The variant a built kernel folder was compiled as ("fast-libmvec", "fast" or "portable")."""
    try:
        return (Path(folder) / "BUILD").read_text().split()[0]
    except (OSError, IndexError):
        return "unknown"


class ArRotor(ctypes.Structure):
    """Mirror of ``ArRotor`` in ar_model.h."""

    _fields_ = [("nb", ctypes.c_double), ("radius", ctypes.c_double), ("chord", ctypes.c_double),
                ("root_cutout", ctypes.c_double), ("n_sections", ctypes.c_int), ("inflow", ctypes.c_int),
                ("dx", ctypes.c_double), ("area", ctypes.c_double), ("sigma", ctypes.c_double),
                ("m_rot", ctypes.c_double), ("m_recovery", ctypes.c_double), ("inertia", ctypes.c_double),
                ("kappa", ctypes.c_double), ("tip_loss", ctypes.c_int), ("ground_effect", ctypes.c_int),
                ("blade_tip", ctypes.c_double), ("tip_w_partial", ctypes.c_double),
                ("tip_n_full", ctypes.c_int)]


_D = ctypes.c_double
_P = ctypes.POINTER(ctypes.c_double)
INFLOW = {"paper": 0, "momentum": 1, "johnson": 2, "castles_gray-calibrated": 3}  # AR_INFLOW_*, the order of inflow.INFLOW_MODELS
ATMOSPHERE = {"thesis": 0, "isa": 1}
PERFORMANCE_KEYS = ("thrust", "torque", "v_i", "U_P", "CdR", "lambda_axial", "stalled_fraction", "domega_dt")
OBLIQUE_KEYS = ("thrust", "torque", "H", "side_force", "rolling_moment", "pitching_moment", "v_i", "U_P", "mu",
                "profile_power", "domega_dt", "stalled_fraction", "CdR",
                "lambda_axial")  # ArObliqueOut's order (ar_oblique.h)
ATMOSPHERE_KEYS = ("rho", "temperature", "pressure", "mu", "speed_of_sound", "g")


def _ptr(a: np.ndarray):
    return a.ctypes.data_as(_P)


class NativeKernel:
    """The compiled kernel with its tables loaded (one context: use one kernel per thread)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.lib = lib = ctypes.CDLL(str(self.folder / LIB_NAME))
        lib.ar_context_new.restype = ctypes.c_void_p
        lib.ar_context_new.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_size_t]
        lib.ar_context_free.argtypes = [ctypes.c_void_p]
        lib.ar_api_rotor_init.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), _D, _D, _D, _D,
                                          ctypes.c_int, ctypes.c_int, ctypes.c_char_p, ctypes.c_size_t]
        lib.ar_api_rotor_performance.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), ctypes.c_int] + [_P] * 8
        lib.ar_api_rotor_set_options.argtypes = [ctypes.POINTER(ArRotor), ctypes.c_int, _D, ctypes.c_int,
                                                 ctypes.c_char_p, ctypes.c_size_t]
        lib.ar_api_rotor_set_blade_tip_loss.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), _D,
                                                        ctypes.c_char_p, ctypes.c_size_t]
        lib.ar_api_rotor_dynamic_inflow.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), ctypes.c_int] + [_P] * 9
        lib.ar_api_atmosphere.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, _P, _P]
        lib.ar_api_rotor_oblique.argtypes = [ctypes.c_void_p, ctypes.POINTER(ArRotor), ctypes.c_int, ctypes.c_int,
                                             ctypes.c_int] + [_P] * 9 + [ctypes.POINTER(ctypes.c_long)]
        lib.ar_api_take_sweeps.restype = ctypes.c_long
        lib.ar_api_take_sweeps.argtypes = [ctypes.c_void_p]
        lib.ar_api_set_reference_sections.argtypes = [ctypes.c_void_p, ctypes.c_int]
        lib.ar_api_stage_drag_area.restype = _D
        lib.ar_api_stage_drag_area.argtypes = [ctypes.c_void_p, _D, _D]
        lib.ar_api_body.argtypes = [ctypes.c_void_p, _D, _D, _D, _D, _D, _D, _P, _P]
        lib.ar_api_eom.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_int, _P, _P]
        lib.ar_api_sizeof_eom.argtypes = [ctypes.c_int]
        if [lib.ar_api_sizeof_eom(k) for k in (0, 1)] != [8 * len(RATE_INPUTS), 8 * len(OUTPUT_INPUTS)]:
            raise NativeUnavailable("ArEomIn / ArEomRowIn layout mismatch between ar_model.h and eom_expressions.py")
        if lib.ar_api_sizeof_rotor() != ctypes.sizeof(ArRotor):
            raise NativeUnavailable("ArRotor layout mismatch between ar_model.h and library.py")
        err = ctypes.create_string_buffer(512)
        self._ctx = lib.ar_context_new(str(self.folder).encode(), err, 512)
        if not self._ctx:
            raise NativeUnavailable(err.value.decode())

    def __del__(self):
        ctx, self._ctx = getattr(self, "_ctx", None), None
        if ctx:
            self.lib.ar_context_free(ctx)

    def rotor(self, nb, radius_m, chord_m, root_cutout_m=0.1, n_sections=20, inflow="paper",
              tip_loss=False, induced_power_factor=1.0, ground_effect=False,
              blade_tip_loss=None) -> ArRotor:
        """An ``ArRotor`` validated by the C code (with the inflow options of
        :class:`~autorotation.physics.rotor.Rotor`); ValueError with its message if invalid."""
        r = ArRotor()
        err = ctypes.create_string_buffer(512)
        if inflow not in INFLOW:
            raise ValueError(f"inflow model must be one of {tuple(INFLOW)}, got {inflow!r}")
        if self.lib.ar_api_rotor_init(self._ctx, ctypes.byref(r), float(nb), float(radius_m), float(chord_m),
                                      float(root_cutout_m), int(n_sections), INFLOW[inflow], err, 512):
            raise ValueError(err.value.decode())
        if self.lib.ar_api_rotor_set_options(ctypes.byref(r), int(bool(tip_loss)), float(induced_power_factor),
                                             int(bool(ground_effect)), err, 512):
            raise ValueError(err.value.decode())
        B = check_blade_tip_loss(blade_tip_loss, chord_m, radius_m)   # the form's B, as Rotor's
        if B is not None and self.lib.ar_api_rotor_set_blade_tip_loss(self._ctx, ctypes.byref(r), float(B),
                                                                      err, 512):
            raise ValueError(err.value.decode())
        return r

    @staticmethod
    def _flat(*arrays):
        arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in arrays))
        return arrays[0].shape, [np.ascontiguousarray(a.ravel()) for a in arrays]

    def rotor_performance(self, rotor: ArRotor, V_c, omega, theta, rho, mu, weight, height=None) -> dict:
        """Rotor.performance's scalar outputs at the (broadcast) operating points, as a dict of arrays
        (``height``: the rotor's height above the ground in m for the ground effect, None: none)."""
        shape, flat = self._flat(V_c, omega, theta, rho, mu, weight, np.nan if height is None else height)
        out = np.empty((flat[0].size, 8))
        self.lib.ar_api_rotor_performance(self._ctx, ctypes.byref(rotor), flat[0].size,
                                          *(_ptr(a) for a in flat), _ptr(out))
        return {k: out[:, i].reshape(shape) for i, k in enumerate(PERFORMANCE_KEYS)}

    def rotor_dynamic_inflow(self, rotor: ArRotor, V_c, v_i, omega, theta, rho, mu, weight, height=None):
        """Rotor.dynamic_inflow_rate at the (broadcast) points: (T N, Q N m, d v_i/dt m/s^2) arrays."""
        shape, flat = self._flat(V_c, v_i, omega, theta, rho, mu, weight, np.nan if height is None else height)
        out = np.empty((flat[0].size, 3))
        self.lib.ar_api_rotor_dynamic_inflow(self._ctx, ctypes.byref(rotor), flat[0].size,
                                             *(_ptr(a) for a in flat), _ptr(out))
        return tuple(out[:, i].reshape(shape) for i in range(3))

    def rotor_oblique(self, rotor: ArRotor, V_c, V_h, omega, theta, rho, mu, weight, height=None, n_psi=12,
                      inflow_gradient=None, warm=False) -> dict:
        """physics.oblique.oblique_performance's outputs at the (broadcast) points, by the compiled
        kernel (ar_rotor_oblique), as a dict of arrays (NaN rows where a point failed); ``warm``: the
        inflow solve warm-started along the points (ar_rotor_oblique_from), the counts of warm and
        cold solves under "n_warm_cold"."""
        from ..physics.oblique import INFLOW_GRADIENTS, check_inflow_gradient, check_n_psi

        n_psi = check_n_psi(n_psi)
        gradient = INFLOW_GRADIENTS.index(check_inflow_gradient(inflow_gradient))
        shape, flat = self._flat(V_c, V_h, omega, theta, rho, mu, weight, np.nan if height is None else height)
        out = np.empty((flat[0].size, len(OBLIQUE_KEYS)))
        counts = (ctypes.c_long * 2)()
        self.lib.ar_api_rotor_oblique(self._ctx, ctypes.byref(rotor), n_psi, gradient, flat[0].size,
                                      *(_ptr(a) for a in flat), _ptr(out), counts if warm else None)
        res = {k: out[:, i].reshape(shape) for i, k in enumerate(OBLIQUE_KEYS)}
        if warm:
            res["n_warm_cold"] = (counts[0], counts[1])
        return res

    def set_reference_sections(self, on: bool):
        """Evaluate the blade elements with casadi's per-element functions (True) or the generated
        section loop (False, the default); for the tests that compare the two."""
        self.lib.ar_api_set_reference_sections(self._ctx, int(bool(on)))

    def take_sweeps(self) -> int:
        """Blade-element sweeps of this context's work area since the last call (the integration
        of a descent counts there; its output table's rows do not)."""
        return int(self.lib.ar_api_take_sweeps(self._ctx))

    def atmosphere(self, model, h) -> dict:
        h = np.ascontiguousarray(np.asarray(h, dtype=float).ravel())
        out = np.empty((h.size, 6))
        self.lib.ar_api_atmosphere(self._ctx, ATMOSPHERE[model], h.size, _ptr(h), _ptr(out))
        return {k: out[:, i] for i, k in enumerate(ATMOSPHERE_KEYS)}

    def stage_drag_area(self, length_m, diameter_m) -> float:
        return self.lib.ar_api_stage_drag_area(self._ctx, float(length_m), float(diameter_m))

    def _eom(self, row, names, n_out, inputs):
        cols = np.broadcast_arrays(*(np.asarray(inputs[k], dtype=float) for k in names))
        rows = np.ascontiguousarray(np.stack([c.ravel() for c in cols], axis=-1))
        out = np.empty((rows.shape[0], n_out))
        if self.lib.ar_api_eom(self._ctx, row, rows.shape[0], _ptr(rows), _ptr(out)):
            raise FloatingPointError("a generated equation of motion failed")
        return out

    def eom_rates(self, **inputs) -> dict:
        """The generated ``arx_eom_rates`` on arrays of its inputs (:data:`.eom_expressions.RATE_INPUTS`,
        broadcast): {output name: array}."""
        out = self._eom(0, RATE_INPUTS, len(RATE_OUTPUTS), inputs)
        return {k: out[:, i] for i, k in enumerate(RATE_OUTPUTS)}

    def eom_outputs(self, **inputs) -> dict:
        """The generated ``arx_eom_outputs`` (one output-table row per input row): {channel: array}."""
        out = self._eom(1, OUTPUT_INPUTS, len(OUTPUT_CHANNELS), inputs)
        return {k: out[:, i] for i, k in enumerate(OUTPUT_CHANNELS)}

    def body(self, thrust, rho, v, mass, g, drag_area):
        drag, a_v = _D(), _D()
        self.lib.ar_api_body(self._ctx, *(float(x) for x in (thrust, rho, v, mass, g, drag_area)),
                             ctypes.byref(drag), ctypes.byref(a_v))
        return drag.value, a_v.value


@functools.lru_cache(maxsize=None)
def load() -> NativeKernel:
    """The cached native kernel (built on first use); NativeUnavailable if it cannot be."""
    return NativeKernel(build())
