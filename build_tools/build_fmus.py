#!/usr/bin/env python
"""Build the native FMUs of the autorotation project (FMI 2.0 and 3.0 Co-Simulation), reproducibly.

    python build_tools/build_fmus.py [--out fmus] [--check]

writes

* ``fmus/{atmosphere,rotor,body}.fmu``       FMI 2.0 Co-Simulation,
* ``fmus/fmi3/{atmosphere,rotor,body}.fmu``  FMI 3.0 Co-Simulation, from the same C,
* ``fmus/controller.fmu``, ``fmus/fmi3/controller.fmu``  the closed-loop flare controller: the casadi-generated
                                             period ``ctrl_generated.c`` (``loop_codegen.py``) under ``fmu_controller.c``,
* ``fmus/descent.fmu``, ``fmus/fmi3/descent.fmu``  the whole descent in C (no Python): the compiled
                                             descent ``ar_descent*.c`` under ``fmu_descent.c``
                                             (``build_descent_fmu.py`` builds these two alone).

Each FMU is self-contained C: the native kernel written by
:func:`autorotation.native.codegen.write_kernel` (casadi-generated physics + the glue of
``native/c/``; descent.fmu also ``ar_descent.c`` with its model, integrators, table and kept steps, compiled with ``AR_NO_THREADS``: no pthreads), the FMI
layer of ``components/autorotation/fmi/c/`` (``fmu_core.c`` shared by all,
``fmu_<name>.c`` the model, ``fmu_fmi2.c`` or ``fmu_fmi3.c`` the entry points) and ``fmu_model.h``,
generated here from :mod:`autorotation.fmi.native_spec` together with ``modelDescription.xml``.  The
archive holds

* ``binaries/``: linux64 / x86_64-linux (zig cc for glibc >= 2.17, :data:`GLIBC_MIN`: the binaries load
  on RHEL/CentOS 7 and later), win64 / x86_64-windows (x86_64-w64-mingw32-gcc,
  static libgcc, only system DLLs), darwin64 (FMI 2: one universal x86_64 + arm64 Mach-O) /
  x86_64-darwin + aarch64-darwin (FMI 3), cross-compiled with zig (``python -m ziglang cc``) for macOS
  >= 10.13 (x86_64) / 11.0 (arm64) (:data:`MACOS_MIN`); the macOS binaries are built but not run here;
* ``sources/``: every C file (FMI 2: listed in ``<SourceFiles>``; FMI 3: ``sources/buildDescription.xml``)
  so ``fmpy compile`` or any tool builds it for another platform (the FMI headers come from the tool);
* ``resources/``: the data tables the model reads (rotor: polar.bin; atmosphere: the two atmospheres),
  each once.

All compilers get ``-O2 -ffp-contract=off`` (no fused multiply-add: the same arithmetic on every
platform) and hidden visibility (only the FMI functions are exported).  Zips are deterministic:
sorted entries, fixed timestamps and permissions; the guid / instantiation token is a uuid5 of
everything else in the archive.  ``--check`` rebuilds into a temporary directory and exits 1 if
``--out`` differs.

(The former pythonfmu FMUs are gone from the package: the component ones' released interface is recorded
in ``tests/data/released_fmu_interface.json``, ``build_tools/benchmark_fmus.py`` rebuilds them from
the git revision that still had them, for its side-by-side timing; the pythonfmu descent.fmu was
replaced by the native one, same variables and value references, in issue 30.)
"""
from __future__ import annotations

import reproducible_numpy  # noqa: E402  (before numpy: the same bits on every x86-64 machine)

reproducible_numpy.pin()

import argparse
import concurrent.futures
import hashlib
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import uuid
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from fmi_doc_tables import DOC, render_docs  # noqa: E402
from fmu_archive import (DISPLAY_UNITS, GUID_NAMESPACE, _serialize, _write_zip,  # noqa: E402
                         type_definitions, unit_definitions)

ROOT = HERE.parent
PACKAGE = ROOT / "components" / "autorotation"
FMI_C = PACKAGE / "fmi" / "c"
DEFAULT_OUT = ROOT / "fmus"
COMPONENTS = ("atmosphere", "rotor", "body")
FMU_MAX_VARS = 96  # fmu_core.h: value references 0 .. 95 (with gaps: each issue has its own range)
KERNEL_SOURCES = ("ar_constants.h", "ar_generated.c", "ar_generated.h", "ar_model.c", "ar_model.h",
                  "ar_tables.c", "ar_solvers.c", "ar_flight.c", "ar_sections.c", "ar_sections.h", "ar_oblique.c",
                  "ar_oblique.h", "ar_oblique_sections.c", "ar_oblique_sections.h", "ar_api.h", "ar_descent.h")
CORE_SOURCES = ("fmu_core.c", "fmu_core.h")
DESCENT = "descent"  # descent.fmu: the compiled descent (ar_descent*.c) in C, no Python
# kernel files a model needs beyond KERNEL_SOURCES, and its compiler definitions (descent.fmu runs
# the compiled descent on the calling thread: no pthreads, so no libpthread needed on old glibc;
# the model, its integrators, its table and the kept-steps API, not the batch)
CONTROLLER = "controller"  # controller.fmu: the closed loop's controller (ctrl_generated.c, loop_codegen.py)
MODEL_SOURCES = {DESCENT: ("ar_descent.c", "ar_descent_model.c", "ar_integrators.c", "ar_ros_step.c", "ar_table.c",
                           "ar_kept.c", "ar_descent_internal.h", "ar_ros_step.h", "ar_rk45.h", "ar_rosenbrock.h"),
                 CONTROLLER: ("ctrl_generated.c", "ctrl_generated.h")}
MODEL_DEFINES = {DESCENT: ["-DAR_NO_THREADS"]}
# FMI-layer files of one model beyond fmu_<name>.c (fmi/c/, split by concern: each under ~500 lines)
FMI_MODEL_SOURCES = {"rotor": ("fmu_rotor_flap.c", "fmu_rotor_flap.h"), "body": ("fmu_body6.c", "fmu_body.h")}
CFLAGS = ["-std=c99", "-O2", "-ffp-contract=off", "-fvisibility=hidden", "-Wall"]
# the oldest macOS the darwin binaries load on (LC_VERSION_MIN_MACOSX / LC_BUILD_VERSION minos; zig's
# default would be its own host SDK's, 15.0): 11.0 is the first macOS on arm64; 10.13 on x86_64, the
# oldest the issue asks for (zig 0.17 also accepts older ones; the code uses only libc and libm)
MACOS_MIN = {"x86_64": "10.13", "aarch64": "11.0"}
# the oldest glibc the Linux binaries load on: zig links them against its glibc 2.17 stubs (the
# manylinux2014 baseline: RHEL/CentOS 7), so libm's hypot, exp, log and pow bind to GLIBC_2.2.5, not
# to the GLIBC_2.29 / 2.35 versions the system gcc here picks (RHEL 8/9, Ubuntu 20.04 and Debian 11
# lack 2.35); tests/test_linux_glibc.py reads every Linux binary's versioned needs
GLIBC_MIN = "2.17"
# FMI 2 platform folder, FMI 3 platform tuple, compiler command, extra flags, library suffix
PLATFORMS = {
    "x86_64-linux": ("linux64", [sys.executable, "-m", "ziglang", "cc", "-target",
                                 f"x86_64-linux-gnu.{GLIBC_MIN}"], ["-fPIC"], ".so"),
    "x86_64-windows": ("win64", ["x86_64-w64-mingw32-gcc"], ["-static-libgcc", "-Wl,--no-insert-timestamp"], ".dll"),
    "x86_64-darwin": ("darwin64", [sys.executable, "-m", "ziglang", "cc", "-target",
                                   f"x86_64-macos.{MACOS_MIN['x86_64']}"], ["-fPIC"], ".dylib"),
    "aarch64-darwin": ("darwin64", [sys.executable, "-m", "ziglang", "cc", "-target",
                                    f"aarch64-macos.{MACOS_MIN['aarch64']}"], ["-fPIC"], ".dylib"),
}
LOG_CATEGORIES = (("logStatusWarning", "warnings"), ("logStatusDiscard", "discarded steps (bad inputs)"),
                  ("logStatusError", "errors (always reported, whatever loggingOn)"),
                  ("logAll", "informational messages (only with logging on)"))


class BuildError(RuntimeError):
    pass


def fmi_include_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "c-code"


# ------------------------------------------------------------------------------ model description
def _num(x) -> str:
    return repr(float(x)) if not float(x).is_integer() or abs(x) >= 1e16 else f"{float(x):.16g}"


def _start_text(v) -> str:
    if v.type == "Real":  # the shortest text that reads back as the same double
        return repr(float(v.start)).removesuffix(".0")
    if v.type == "Boolean":
        return "true" if v.start else "false"
    return str(int(v.start)) if v.type == "Integer" else str(v.start)


def _units(root, vars_, fmi3: bool):
    root.append(unit_definitions({v.unit for v in vars_ if v.type == "Real"} | ({"s"} if fmi3 else set())))


def model_description(component: str, fmi_version: int, token: str, sources: list[str]) -> ET.Element:
    """modelDescription.xml of one native FMU (see the module docstring of native_spec)."""
    import autorotation
    import casadi
    from fmu_specs import DEFAULT_EXPERIMENTS, DESCRIPTIONS, MODEL_IDENTIFIERS, variables

    vars_ = variables(component)
    mid = MODEL_IDENTIFIERS[component]
    fmi3 = fmi_version == 3
    attrs = {"fmiVersion": "3.0" if fmi3 else "2.0", "modelName": mid}
    attrs["instantiationToken" if fmi3 else "guid"] = token
    attrs.update(description=DESCRIPTIONS[component], author="autorotation project",
                 version=autorotation.__version__,
                 generationTool=f"autorotation build_tools/build_fmus.py (native C, casadi {casadi.__version__})",
                 variableNamingConvention="structured")
    if not fmi3:
        attrs["numberOfEventIndicators"] = "0"
    root = ET.Element("fmiModelDescription", attrs)
    cs = dict(modelIdentifier=mid, needsExecutionTool="false", canHandleVariableCommunicationStepSize="true",
              canBeInstantiatedOnlyOncePerProcess="false", maxOutputDerivativeOrder="0")
    if fmi3:
        cs.update(canGetAndSetFMUState="true", canSerializeFMUState="true", providesDirectionalDerivatives="false",
                  providesAdjointDerivatives="false", providesPerElementDependencies="false",
                  hasEventMode="false", providesIntermediateUpdate="false", canReturnEarlyAfterIntermediateUpdate="false")
        ET.SubElement(root, "CoSimulation", cs)
    else:
        cs.update(canInterpolateInputs="false", canRunAsynchronuously="false", canNotUseMemoryManagementFunctions="true",
                  canGetAndSetFMUstate="true", canSerializeFMUstate="true", providesDirectionalDerivative="false")
        el = ET.SubElement(root, "CoSimulation", cs)
        files = ET.SubElement(el, "SourceFiles")
        for name in sources:
            if name.endswith(".c"):
                ET.SubElement(files, "File", name=name)
    _units(root, vars_, fmi3)
    if not fmi3:
        root.append(type_definitions({v.type for v in vars_ if v.type != "Real"}))
    cats = ET.SubElement(root, "LogCategories")
    for name, desc in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", name=name, description=desc)
    t0, t1, dt = DEFAULT_EXPERIMENTS[component]
    ET.SubElement(root, "DefaultExperiment", startTime=_num(t0), stopTime=_num(t1), stepSize=_num(dt))
    mv = ET.SubElement(root, "ModelVariables")
    index = {}
    if fmi3:
        ET.SubElement(mv, "Float64", name="time", valueReference="1000", causality="independent",
                      variability="continuous", description="simulation time [s]", unit="s")
    for k, v in enumerate(vars_, start=1):
        index[v.name] = k
        common = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                  "causality": v.causality, "variability": v.variability}
        if v.initial:
            common["initial"] = v.initial
        if fmi3:
            tag = {"Real": "Float64", "Integer": "Int32"}.get(v.type, v.type)
            extra = {}
            if v.type == "Real":
                extra["unit"] = v.unit
                if v.unit in DISPLAY_UNITS:
                    extra["displayUnit"] = DISPLAY_UNITS[v.unit][0]
            if v.start is not None and v.type != "String":
                extra["start"] = _start_text(v)
            el = ET.SubElement(mv, tag, {**common, **extra})
            if v.type == "String":
                ET.SubElement(el, "Start", value=str(v.start))
        else:
            sv = ET.SubElement(mv, "ScalarVariable", common)
            extra = {}
            if v.type == "Real":
                extra["unit"] = v.unit
                if v.unit in DISPLAY_UNITS:
                    extra["displayUnit"] = DISPLAY_UNITS[v.unit][0]
            else:
                extra["declaredType"] = f"Dimensionless.{v.type}"
            if v.start is not None:
                extra["start"] = _start_text(v)
            ET.SubElement(sv, v.type, extra)
    ms = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in vars_ if v.causality == "output"]
    calculated = [v for v in outputs if v.initial == "calculated"]
    if fmi3:
        vr = {v.name: v.vr for v in vars_}
        for v in outputs:
            ET.SubElement(ms, "Output", valueReference=str(v.vr), dependencies=" ".join(str(vr[d]) for d in v.deps))
        for v in calculated:
            ET.SubElement(ms, "InitialUnknown", valueReference=str(v.vr),
                          dependencies=" ".join(str(vr[d]) for d in initial_dependencies(v, vars_)))
    else:
        outs = ET.SubElement(ms, "Outputs")
        for v in outputs:
            ET.SubElement(outs, "Unknown", index=str(index[v.name]),
                          dependencies=" ".join(str(index[d]) for d in v.deps))
        init = ET.SubElement(ms, "InitialUnknowns")
        for v in calculated:
            ET.SubElement(init, "Unknown", index=str(index[v.name]),
                          dependencies=" ".join(str(index[d]) for d in initial_dependencies(v, vars_)))
    return root


def initial_dependencies(v, vars_) -> list:
    """The variables the initial value of the calculated output ``v`` depends on: its inputs
    (``deps``, as in Outputs) and the FMU's parameters (its value at initialisation is computed from
    them: a state from its start parameter, a load from the rotor's geometry and the inputs), in
    model-description order.  A superset of the parameters is harmless (they are not connected);
    the inputs are exact, so a master sees no algebraic loop that is not there (an InitialUnknown
    without ``dependencies`` counts as depending on every input: OMSimulator then reports loops)."""
    return [w.name for w in vars_ if w.name in v.deps or w.causality == "parameter"]


def model_header(component: str, token: str) -> str:
    """fmu_model.h: the value references, the variable table (with start values) and the token."""
    from fmu_specs import variables

    vars_ = variables(component)
    types = {"Real": "VT_REAL", "Integer": "VT_INTEGER", "Boolean": "VT_BOOLEAN", "String": "VT_STRING"}
    causes = {"parameter": "CA_PARAMETER", "input": "CA_INPUT", "output": "CA_OUTPUT"}
    lines = [f"/* Generated by build_tools/build_fmus.py from autorotation/fmi/native_spec.py ({component}): "
             "do not edit. */", "#ifndef FMU_MODEL_H", "#define FMU_MODEL_H", '#include "fmu_core.h"', ""]
    for k, v in enumerate(vars_):
        if v.vr in [w.vr for w in vars_[:k]] or not 0 <= v.vr < FMU_MAX_VARS:
            raise BuildError(f"{component}: value references must be unique and lie in [0, {FMU_MAX_VARS}) "
                             f"({v.name}: {v.vr})")
        lines.append(f"#define VR_{v.name} {v.vr}")
    # the table and the token once per FMU: a model's second file (FMI_MODEL_SOURCES) defines
    # FMU_MODEL_VRS_ONLY and sees the value references and constants only
    lines += ["", f"#define FMU_N_VARS {len(vars_)}", "#ifndef FMU_MODEL_VRS_ONLY",
              "static const FmuVar fmu_vars[FMU_N_VARS] = {"]
    for v in vars_:
        value = v.start if v.start is not None else v.value0
        num = "0.0" if v.type == "String" else repr(float(value))
        s = f'"{v.start}"' if v.type == "String" else "NULL"
        lines.append(f'    {{{v.vr}, "{v.name}", {types[v.type]}, {causes[v.causality]}, {num}, {s}}},')
    lines += ["};", f'const char *const fmu_token = "{token}";', "#endif"]
    from fmu_specs import header_constants

    consts = header_constants(component)
    if consts:
        lines += ["", "/* constants of the Python core (native_spec.header_constants) */"]
        lines += [f"#define FMU_{k} {float(v)!r}" for k, v in consts.items()]
    lines += ["", "#endif", ""]
    return "\n".join(lines)


# ------------------------------------------------------------------------------------ compiling
def _run(cmd, cwd):
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(map(str, cmd[:6]))} ... failed:\n{proc.stderr[-3000:]}")
    return proc


def compile_objects(platform: str, src: Path, c_files: list[str], obj_dir: Path, defines=()) -> list[Path]:
    """Object files for one platform from the C files in src (compiled there: no absolute paths)."""
    _, cc, flags, _ = PLATFORMS[platform]
    obj_dir.mkdir(parents=True, exist_ok=True)
    objs = []
    for c in c_files:
        obj = obj_dir / (Path(c).stem + ".o")
        _run(cc + CFLAGS + flags + list(defines) + ["-I.", f"-I{fmi_include_dir()}", "-c", c, "-o", str(obj)], src)
        objs.append(obj)
    return objs


def link_library(platform: str, objs: list[Path], out: Path) -> Path:
    """Link in out's folder with relative names only (the Mach-O install name is the output name) and
    strip the symbols (-s): no build path ends up in the binary."""
    _, cc, flags, _ = PLATFORMS[platform]
    for o in objs:
        if o.parent != out.parent:
            shutil.copyfile(o, out.parent / o.name)
    _run(cc + flags + ["-shared", "-s", "-o", out.name] + [o.name for o in objs] + ["-lm"], out.parent)
    return out


def fat_macho(slices: list[tuple[int, int, bytes]]) -> bytes:
    """A universal Mach-O from (cputype, cpusubtype, image) slices (what lipo -create writes)."""
    align = 14  # 2^14 = 16 KiB, as lipo for arm64
    header = struct.pack(">II", 0xCAFEBABE, len(slices))
    offset = 1 << align
    entries, body = b"", b""
    for cputype, subtype, data in slices:
        entries += struct.pack(">iiIII", cputype, subtype, offset, len(data), align)
        pad = (-len(data)) % (1 << align)
        body += data + b"\0" * pad
        offset += len(data) + pad
    head = header + entries
    return head + b"\0" * ((1 << align) - len(head)) + body


# ----------------------------------------------------------------------------------- one FMU
def _digest(parts: dict[str, bytes]) -> str:
    h = hashlib.sha256()
    for name in sorted(parts):
        h.update(name.encode() + b"\0" + str(len(parts[name])).encode() + b"\0" + parts[name])
    return h.hexdigest()


def stage_fmu(component: str, fmi_version: int, kernel: Path, work: Path) -> tuple[dict, Path, list[str]]:
    """Sources and resources of one FMU in work/; returns (entries without binaries, source dir, C files)."""
    api = f"fmu_fmi{fmi_version}.c"
    src = work / "sources"
    src.mkdir(parents=True)
    kernel_names = list(KERNEL_SOURCES) + list(MODEL_SOURCES.get(component, ()))
    names = kernel_names + list(CORE_SOURCES) + [f"fmu_{component}.c", *FMI_MODEL_SOURCES.get(component, ()), api]
    for name in kernel_names:
        shutil.copyfile(kernel / name, src / name)
    for name in names[len(kernel_names):]:
        shutil.copyfile(FMI_C / name, src / name)
    from fmu_specs import TABLES

    entries = {f"sources/{n}": (src / n).read_bytes() for n in names}
    for table in TABLES[component]:
        entries[f"resources/{table}"] = (kernel / table).read_bytes()
    # the token: a digest of everything else (sources, tables, the model description without it)
    provisional = _serialize(model_description(component, fmi_version, "", sorted(names + ["fmu_model.h"])))
    token = "{%s}" % uuid.uuid5(GUID_NAMESPACE, _digest({**entries, "md": provisional,
                                                          "header": model_header(component, "").encode()}))
    header = model_header(component, token)
    (src / "fmu_model.h").write_text(header)
    entries["sources/fmu_model.h"] = header.encode()
    names = sorted(names + ["fmu_model.h"])
    entries["modelDescription.xml"] = _serialize(model_description(component, fmi_version, token, names))
    if fmi_version == 3:
        from fmu_specs import MODEL_IDENTIFIERS

        bd = ET.Element("fmiBuildDescription", fmiVersion="3.0")
        cfg = ET.SubElement(bd, "BuildConfiguration", modelIdentifier=MODEL_IDENTIFIERS[component])
        fs = ET.SubElement(cfg, "SourceFileSet", language="C99")
        for n in names:
            if n.endswith(".c"):
                ET.SubElement(fs, "SourceFile", name=n)
        for d in MODEL_DEFINES.get(component, ()):  # after the SourceFiles (the schema's order)
            ET.SubElement(fs, "PreprocessorDefinition", name=d.removeprefix("-D"))
        entries["sources/buildDescription.xml"] = _serialize(bd)
    return entries, src, [n for n in names if n.endswith(".c")]


def build_component(component: str, fmi_version: int, kernel: Path, common: dict, out: Path, pool) -> Path:
    """One FMU; ``common``: {platform: object files of the kernel, the core and the FMI entry points}."""
    from fmu_specs import MODEL_IDENTIFIERS

    mid = MODEL_IDENTIFIERS[component]
    model = [f"fmu_{component}.c"] + [n for n in FMI_MODEL_SOURCES.get(component, ()) + MODEL_SOURCES.get(component, ())
                                      if n.endswith(".c")]
    with tempfile.TemporaryDirectory(prefix=f"fmu_{component}{fmi_version}_") as tmp:
        tmp = Path(tmp)
        entries, src, _ = stage_fmu(component, fmi_version, kernel, tmp)

        def one(p):
            objs = compile_objects(p, src, model, tmp / "obj" / p, MODEL_DEFINES.get(component, ()))
            return link_library(p, common[p][fmi_version] + objs, tmp / "obj" / p / f"{mid}{PLATFORMS[p][3]}")

        jobs = {p: pool.submit(one, p) for p in PLATFORMS}
        libs = {p: j.result().read_bytes() for p, j in jobs.items()}
    for p, data in libs.items():
        folder2, _, _, suffix = PLATFORMS[p]
        if fmi_version == 3:
            entries[f"binaries/{p}/{mid}{suffix}"] = data
        elif not p.endswith("darwin"):
            entries[f"binaries/{folder2}/{mid}{suffix}"] = data
    if fmi_version == 2:  # FMI 2 has one darwin64 folder: a universal binary of both architectures
        entries[f"binaries/darwin64/{mid}.dylib"] = fat_macho(
            [(0x01000007, 3, libs["x86_64-darwin"]), (0x0100000C, 0, libs["aarch64-darwin"])])
    out.parent.mkdir(parents=True, exist_ok=True)
    _write_zip(out, entries)
    return out


def common_objects(kernel: Path, pool) -> dict:
    """{platform: {2: objects, 3: objects}}: the kernel, fmu_core.c and the FMI entry points, compiled
    once per platform in ``kernel`` (the FMI C files are copied there)."""
    for name in CORE_SOURCES + ("fmu_fmi2.c", "fmu_fmi3.c"):
        shutil.copyfile(FMI_C / name, kernel / name)
    shared = [n for n in KERNEL_SOURCES + CORE_SOURCES if n.endswith(".c")]
    jobs = {p: pool.submit(compile_objects, p, kernel, shared + ["fmu_fmi2.c", "fmu_fmi3.c"], kernel / "obj" / p)
            for p in PLATFORMS}
    out = {}
    for p, j in jobs.items():
        objs = j.result()
        base = objs[:len(shared)]
        out[p] = {2: base + [objs[len(shared)]], 3: base + [objs[len(shared) + 1]]}
    return out


def write_kernel(directory: Path, controller: bool = False) -> Path:
    """The native kernel in ``directory``; ``controller``: also controller.fmu's period (loop_codegen)."""
    from autorotation.native import codegen

    codegen.write_kernel(directory)
    if controller:
        from autorotation.control.closed_loop import loop_codegen

        loop_codegen.write(directory)
    return directory


def build_all(out_dir: Path, verbose: bool = True, descent: bool = True, components: bool = True,
              controller: bool = True) -> list[Path]:
    """The six native component FMUs (``components``), descent.fmu (``descent``) and controller.fmu
    (``controller``), FMI 2.0 and 3.0."""
    out_dir = Path(out_dir)
    built = []
    t0 = time.perf_counter()
    names = (COMPONENTS if components else ()) + ((DESCENT,) if descent else ()) + \
        ((CONTROLLER,) if controller else ())
    with tempfile.TemporaryDirectory(prefix="build_fmus_kernel_") as k, \
            concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        kernel = write_kernel(Path(k), controller=CONTROLLER in names)
        common = common_objects(kernel, pool)
        for version in (2, 3):
            for c in names:
                path = out_dir / (f"{c}.fmu" if version == 2 else f"fmi3/{c}.fmu")
                build_component(c, version, kernel, common, path, pool)
                built.append(path)
                if verbose:
                    print(f"built {path} ({path.stat().st_size / 1e6:.2f} MB), {time.perf_counter() - t0:.1f} s")
    return built


def check(out_dir: Path) -> list[str]:
    """Names of the FMUs in out_dir that differ from a fresh build (or are missing)."""
    stale = []
    with tempfile.TemporaryDirectory(prefix="build_fmus_check_") as tmp:
        for fresh in build_all(Path(tmp), verbose=False):
            rel = fresh.relative_to(tmp)
            committed = Path(out_dir) / rel
            if not committed.exists():
                stale.append(f"{rel} (missing)")
            elif committed.read_bytes() != fresh.read_bytes():
                stale.append(str(rel))
    return stale


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT,
                        help="output directory (with --check: the directory to check), default fmus/")
    parser.add_argument("--check", action="store_true",
                        help="rebuild into a temporary directory and exit 1 if --out is stale")
    parser.add_argument("--only", choices=("components", "descent", "controller"),
                        help="build only these FMUs (not with --check)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    if args.check:
        stale = check(args.out)
        if stale:
            print(f"stale FMUs in {args.out} (run python build_tools/build_fmus.py): " + ", ".join(stale),
                  file=sys.stderr)
            return 1
        if render_docs(DOC.read_text()) != DOC.read_text():
            print("docs/fmi.md: variable tables stale (run python build_tools/build_fmus.py)", file=sys.stderr)
            return 1
        print(f"{args.out}: up to date ({time.perf_counter() - t0:.1f} s)")
        return 0
    only = {k: args.only in (None, k) for k in ("components", "descent", "controller")}
    build_all(args.out, **only)
    DOC.write_text(render_docs(DOC.read_text()))
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
