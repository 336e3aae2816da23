#!/usr/bin/env python
"""Build fmus/descent.ssp: the descent system (atmosphere + rotor + body FMUs) as an SSP 1.0 package;
with --closed-loop fmus/closed_loop.ssp: the same three and controller.fmu in the loop.

    python build_tools/build_ssp.py [--fmus fmus] [--out fmus/descent.ssp] [--closed-loop | --six-dof]

descent6.ssp (``--six-dof``, issue 27 item 8): descent.ssp's case with body.fmu in six degrees of
freedom (CONNECTIONS6, docs/fmi.md "Six degrees of freedom").

closed_loop.ssp: the nominal sample of the in-process closed loop (control/closed_loop/simulate.py):
from the no-flare descent's state at 50 m (body h0, v0; rotor omega0, t_deploy 0), controller.fmu's
tracking law with its nominal sensors and servo, 50 Hz (one 0.02 s communication step per control
period), 0 .. 30 s; besides the connections below, body.h, body.v, body.a_v, atmosphere.g and
rotor.omega -> controller.h, v, a_v, g, omega, and controller.theta -> rotor.theta.

The archive holds ``SystemStructure.ssd`` and the three FMUs under ``resources/``.  The SSD
declares each component's connectors (types and units from the FMUs' model descriptions), the
connections of the coupled system and, per component, an inline parameter set with the paper's
scenario (GA design of table 1 from 3000 m at rest; parameter values from
:func:`autorotation.fmi.master.parameter_values`).  Without our master there is nobody to command the
deployment or the flare, so the rotor deploys itself at its parameter ``t_deploy`` = 3.09 s and
theta keeps its start value: the SSP is the no-flare scenario.  Connections::

    body.h -> atmosphere.h           atmosphere.rho -> rotor.rho, body.rho
    body.v -> rotor.V_c              atmosphere.mu  -> rotor.mu
    body.weight -> rotor.weight      atmosphere.g   -> body.g
    rotor.thrust -> body.thrust      rotor.m_recovery -> body.m_recovery
    body.touched_down -> rotor.landed   (Boolean: a host that runs past the touchdown, e.g.
                                         libcosim to the 400 s stop time, parks the rotor instead
                                         of integrating an airborne rotor on a landed stage)
    atmosphere.wind_u -> body.wind_u     body.air_velocity_x -> rotor.V_h_x   rotor.H_x -> body.rotor_force_x
    atmosphere.wind_v -> body.wind_v     body.air_velocity_y -> rotor.V_h_y   rotor.H_y -> body.rotor_force_y
                                        (the wind and the horizontal channels: 0 in still air)
    rotor.thrust_rate, output_time, dthrust_dV_c, thrust_V_c, dthrust_dh, thrust_h
        -> body.thrust_rate, thrust_time, dthrust_dV_c, thrust_V_c, dthrust_dh, thrust_h
    atmosphere.drho_dh -> rotor.drho_dh, body.drho_dh
    atmosphere.h_evaluated -> rotor.rho_height, body.rho_height       body.h -> rotor.h
    rotor.rotor_deployed, deployment_time -> body.rotor_deployed, deployment_time
        (issue 30: an external tool's fixed-step master hands an FMU the others' outputs as they are
        at the communication point, before its own inputs are updated -- libcosim and ecos every
        output of the step start, OMSimulator's oms-ma the direct-feedthrough chain updated first --
        where our Gauss-Seidel master steps the rotor first and hands the body its thrust of the
        step end.  With these channels and the binding rotor.output_rates = true, each output says
        where it was evaluated (time, V_c, h) with its derivatives, and the body and the rotor
        correct to their own step; the deployment is an event for the body: the first step after
        it adds the thrust the previous one lacked when t_deploy fell inside it.  The touchdown
        times agree with ours to 0.01 %; docs/fmi.md)

Every Real connector carries its FMU unit (``<ssc:Real unit="m/s"/>``) and the SSD declares each
unit it uses once, with its SI base-unit exponents taken from the FMUs' ``UnitDefinitions``
(``<ssd:Units><ssc:Unit name="m/s"><ssc:BaseUnit m="1" s="-1"/>``; the build fails if two FMUs
define one unit name differently).  A ``DefaultExperiment`` (0 .. 400 s) carries the Open
Simulation Platform annotation ``osp:FixedStepAlgorithm`` with a base step of 0.05 s: libcosim reads
the algorithm only there (``ssd:DefaultExperiment/ssd:Annotations``), and
``CosimExecution.from_ssp_file(path)`` without a step size crashes the process if it finds none
(libcosimpy 0.0.6 dereferences the missing algorithm).  Entries are sorted with fixed timestamps, so
a rebuild from the same FMUs is byte-identical.
"""
from __future__ import annotations

import sys as _sys
from pathlib import Path as _Path

_sys.path.insert(0, str(_Path(__file__).resolve().parent))
import reproducible_numpy  # noqa: E402  (before numpy: the same bits on every x86-64 machine)

reproducible_numpy.pin()

import argparse
import sys
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "components"))

from fmpy import read_model_description  # noqa: E402

sys.path.insert(0, str(ROOT / "build_tools"))
from build_fmus import _write_zip  # noqa: E402

from autorotation.simulation.descent import Design, Scenario  # noqa: E402
from autorotation.fmi.master import COMPONENTS, parameter_values  # noqa: E402

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OMS_NS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
# The SSP's scenario: bindings that DIFFER from the FMUs' defaults (a tool that drops a binding gives
# other numbers, and the tests notice): from 2500 m instead of 3000, 5 % heavier, the rotor deployed
# at 4 s instead of 3.09 s; the atmosphere chosen through the Integer atmosphere_model (0, 'thesis';
# the FMU's default -1 defers to the String model), never an ssv:String.  The GA design of table 1,
# no flare (nobody commands one without our master).  (An ISA or ISA+10 K day would have been the
# obvious non-default atmosphere, but this rotor then lands at 16-17 m/s instead of 8.5, a regime
# change that hides coupling differences; see docs/fmi.md.)
SSP_SCENARIO = Scenario(h0_m=2500.0, mass_factor=1.05, t_deploy_s=4.0)
PARAMETER_SET = "initialValues"  # every component's inline ssv:ParameterSet: ecos applies sets by name
# String parameter -> its Integer twin (an index into the choices): SSP tools without ssv:String
# (OMSimulator) bind the twin; a String without a twin is bound only if it differs from its default
STRING_TWINS = {("atmosphere", "model"): "atmosphere_model", ("rotor", "inflow"): "inflow_model",
                ("rotor", "mass_model"): "mass_model_index", ("atmosphere", "wind_profile"): "wind_profile_index",
                ("rotor", "airfoil"): "airfoil_index", ("rotor", "inflow_gradient"): "inflow_gradient_index"}
CONNECTIONS = [  # (start element, start connector, end element, end connector)
    ("body", "h", "atmosphere", "h"),
    ("body", "v", "rotor", "V_c"),
    ("atmosphere", "rho", "rotor", "rho"),
    ("atmosphere", "mu", "rotor", "mu"),
    ("body", "weight", "rotor", "weight"),
    ("rotor", "thrust", "body", "thrust"),
    ("atmosphere", "rho", "body", "rho"),
    ("atmosphere", "g", "body", "g"),
    ("rotor", "m_recovery", "body", "m_recovery"),
    ("body", "touched_down", "rotor", "landed"),  # Boolean: the rotor parks once the stage landed
    # the wind and the horizontal channels (all 0 in still air: the axial results unchanged)
    ("atmosphere", "wind_u", "body", "wind_u"),
    ("atmosphere", "wind_v", "body", "wind_v"),
    ("body", "air_velocity_x", "rotor", "V_h_x"),
    ("body", "air_velocity_y", "rotor", "V_h_y"),
    ("rotor", "H_x", "body", "rotor_force_x"),
    ("rotor", "H_y", "body", "rotor_force_y"),
    # issue 30: what a Jacobi master (libcosim, ecos, OMSimulator) needs to give our master's numbers
    ("rotor", "thrust_rate", "body", "thrust_rate"),
    ("rotor", "output_time", "body", "thrust_time"),
    ("atmosphere", "drho_dh", "rotor", "drho_dh"),
    ("atmosphere", "h_evaluated", "rotor", "rho_height"),
    ("atmosphere", "drho_dh", "body", "drho_dh"),
    ("atmosphere", "h_evaluated", "body", "rho_height"),
    ("body", "h", "rotor", "h"),
    ("rotor", "dthrust_dV_c", "body", "dthrust_dV_c"),
    ("rotor", "thrust_V_c", "body", "thrust_V_c"),
    ("rotor", "dthrust_dh", "body", "dthrust_dh"),
    ("rotor", "thrust_h", "body", "thrust_h"),
    ("rotor", "rotor_deployed", "body", "rotor_deployed"),  # Boolean: the deployment as an event
    ("rotor", "deployment_time", "body", "deployment_time"),
]
# descent6.ssp (``--six-dof``): body.fmu with dof = 6 (issue 27, item 8), the channels of
# autorotation/fmi/coupling6.py: the rotor sees the hub's air velocity in hub axes and the body's
# rates, the body the rotor's hub force and moment, speed and inertia; two more atmosphere instances
# give the wind at mid-stage (the stage's loads) and at the hub (the rotor's air); rho, mu, g stay
# those at the stage's base, h (as the in-process 6-DOF)
SIX_DOF_INSTANCES = {"atmosphere_mid": "atmosphere", "atmosphere_hub": "atmosphere"}  # instance -> FMU
_REPLACED = {("body", "v", "rotor", "V_c"): ("body", "hub_air_up", "rotor", "V_c"),
             ("atmosphere", "wind_u", "body", "wind_u"): ("atmosphere_mid", "wind_u", "body", "wind_u"),
             ("atmosphere", "wind_v", "body", "wind_v"): ("atmosphere_mid", "wind_v", "body", "wind_v")}
CONNECTIONS6 = [_REPLACED.get(c, c) for c in CONNECTIONS] + [
    ("body", "h_mid", "atmosphere_mid", "h"),
    ("body", "h_hub", "atmosphere_hub", "h"),
    ("atmosphere_hub", "wind_u", "body", "wind_hub_u"),
    ("atmosphere_hub", "wind_v", "body", "wind_hub_v"),
    *(("body", n, "rotor", n) for n in ("p", "q", "r")),   # the rotor's attitude 0: it works in the hub frame
    ("rotor", "H_x", "body", "hub_force_x"),
    ("rotor", "H_y", "body", "hub_force_y"),
    ("rotor", "flap_hub_moment_x", "body", "hub_moment_x"),
    ("rotor", "flap_hub_moment_y", "body", "hub_moment_y"),
    ("rotor", "omega", "body", "omega"),
    ("rotor", "I_rotor", "body", "I_rotor"),
]
SSP6_SCENARIO = Scenario(h0_m=SSP_SCENARIO.h0_m, mass_factor=SSP_SCENARIO.mass_factor, t_deploy_s=SSP_SCENARIO.t_deploy_s,
                         dof=6)
# closed_loop.ssp (issue 28): controller.fmu wired in, commanding the collective from the body's state
CONTROLLER = "controller"
CLOSED_LOOP_CONNECTIONS = [
    ("body", "h", CONTROLLER, "h"),
    ("body", "v", CONTROLLER, "v"),
    ("body", "a_v", CONTROLLER, "a_v"),
    ("atmosphere", "g", CONTROLLER, "g"),
    ("rotor", "omega", CONTROLLER, "omega"),
    (CONTROLLER, "theta", "rotor", "theta"),
]
CLOSED_LOOP_START_M = 50.0   # the in-process loop's start (control/closed_loop/simulate.py)
CLOSED_LOOP_LAW = "tracking"
CLOSED_LOOP_STOP, CLOSED_LOOP_STEP = 30.0, 0.02   # one communication step per control period (50 Hz)
STOP_TIME = 400.0
BASE_STEP = 0.05
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")  # SSP/FMI BaseUnit exponent order
TYPE_TAG = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
            "String": "String"}


def _q(ns, tag):
    return f"{{{ns}}}{tag}"


def _value(tag, value):
    if tag == "Real":
        return repr(float(value))
    if tag == "Boolean":
        return "true" if value else "false"
    return str(int(value)) if tag == "Integer" else str(value)


def _package_modules(fmu: Path) -> set:
    with zipfile.ZipFile(fmu) as zf:
        return {n for n in zf.namelist() if n.startswith("resources/autorotation/")}


def element_order(fmu_dir: Path) -> list:
    """Components in instantiation order (libcosim instantiates in element order).

    Native FMUs carry no Python package: any order works and this is COMPONENTS' order.  For
    pythonfmu builds (``--fmus`` on a folder of them): the three component FMUs share one Python
    interpreter, hence ``sys.modules``: in a fresh
    process the first FMU that imports ``autorotation`` provides the package to all three.  Every
    FMU now carries the same modules (build_tools/build_fmus.py), so any order works; the check
    stays as a guard: the FMU whose package copy contains the others' goes first, and if none
    does, the SSP runs only in a host where ``autorotation`` is importable, and we warn.
    """
    mods = {c: _package_modules(fmu_dir / f"{c}.fmu") for c in COMPONENTS}
    order = sorted(COMPONENTS, key=lambda c: (-len(mods[c]), COMPONENTS.index(c)))
    first = order[0]
    if not all(mods[c] <= mods[first] for c in COMPONENTS):
        print("warning: no component FMU carries the others' autorotation modules; descent.ssp "
              "needs a host that can import autorotation itself", file=sys.stderr)
    return order


def unit_definitions(mds: dict, used: dict) -> dict:
    """{unit name: SSP BaseUnit attributes} of the units of the connected Real variables, from
    the FMUs' UnitDefinitions (only non-default attributes: exponents != 0, factor != 1,
    offset != 0).  A connector unit no FMU defines, or one name defined differently by two FMUs,
    is a build error (the SSD would declare a unit its FMUs contradict)."""
    out, where = {}, {}
    for c, md in mds.items():
        defs = {u.name: u.baseUnit for u in (md.unitDefinitions or [])}
        for v in md.modelVariables:
            if v.name not in used.get(c, ()) or v.type != "Real" or not getattr(v, "unit", None):
                continue
            b = defs.get(v.unit)
            if b is None:
                raise SystemExit(f"{c}.fmu: variable {v.name} has unit {v.unit!r}, which its "
                                 "UnitDefinitions do not define")
            attrs = {k: str(int(getattr(b, k))) for k in BASE_UNITS if getattr(b, k)}
            if b.factor != 1.0:
                attrs["factor"] = repr(float(b.factor))
            if b.offset != 0.0:
                attrs["offset"] = repr(float(b.offset))
            if v.unit in out and out[v.unit] != attrs:
                raise SystemExit(f"unit {v.unit!r}: {where[v.unit]}.fmu defines {out[v.unit]}, "
                                 f"{c}.fmu defines {attrs}")
            out[v.unit], where[v.unit] = attrs, c
    return out


def bindings(variables: dict, design: Design, scenario: Scenario) -> dict:
    """{component: {parameter: value}} of the SSP: :func:`parameter_values` without String
    values: a String with an Integer twin (:data:`STRING_TWINS`) is bound through the twin (always:
    the index then stands in the SSP for every tool), one without a twin is left unbound if it
    equals the FMU's start value, and is a build error otherwise (no SSP binding every tool
    reads: OMSimulator has no ssv:String and drops String start values)."""
    from autorotation.physics.atmosphere import MODELS
    from autorotation.physics.inflow import INFLOW_MODELS
    from autorotation.physics.structure import MASS_MODELS

    choices = {("atmosphere", "model"): MODELS, ("rotor", "inflow"): INFLOW_MODELS,
               ("rotor", "mass_model"): MASS_MODELS,   # the twins' index orders (fmi/c/fmu_*.c)
               ("atmosphere", "wind_profile"): ("none", "constant", "power_law", "logarithmic"),
               ("rotor", "airfoil"): ("naca0012", "naca0015"), ("rotor", "inflow_gradient"): ("none", "drees")}
    out = parameter_values(design, scenario, variables, deploy_by_input=False)
    if "output_rates" in variables["rotor"]:  # the rotor's thrust_rate for the body (CONNECTIONS)
        out["rotor"]["output_rates"] = True
    for c, params in out.items():
        for name in [n for n in params if variables[c][n].type == "String"]:
            value = params.pop(name)
            twin = STRING_TWINS.get((c, name))
            if twin is not None and twin in variables[c]:
                params[twin] = list(choices[(c, name)]).index(value)
            elif value != variables[c][name].start:
                raise SystemExit(f"{c}.{name} = {value!r} differs from the FMU's default and has no "
                                 "Integer twin: OMSimulator cannot bind it (no ssv:String)")
    return out


def closed_loop_case(variables: dict, design: Design = Design()) -> tuple:
    """(scenario, extra bindings) of closed_loop.ssp: the nominal sample of the in-process loop --
    the no-flare descent's state at CLOSED_LOOP_START_M (h, v, omega), the rotor deployed from t = 0
    at that omega, controller.fmu's CLOSED_LOOP_LAW with the nominal sensors and servo."""
    from autorotation.control.closed_loop.cosim import start_state
    from autorotation.control.closed_loop.fmu_spec import LAW_NAMES

    st = start_state(design, Scenario(), CLOSED_LOOP_START_M)
    sc = Scenario(h0_m=float(st["h"]), v0_m_s=float(st["v"]), t_deploy_s=0.0)
    extra = {"rotor": {"omega0": float(st["omega"])},
             CONTROLLER: {"law": LAW_NAMES.index(CLOSED_LOOP_LAW), "theta_design": float(design.theta_rad)}}
    return sc, extra


def build_ssd(fmu_dir: Path, design: Design = Design(), scenario: Scenario | None = None,
              closed_loop: bool = False, six_dof: bool = False) -> bytes:
    """SystemStructure.ssd of descent.ssp, with ``closed_loop`` of closed_loop.ssp (controller.fmu
    wired in, :func:`closed_loop_case`; ``scenario`` then unused), with ``six_dof`` of descent6.ssp
    (CONNECTIONS6, SSP6_SCENARIO by default)."""
    for prefix, ns in (("ssd", SSD_NS), ("ssc", SSC_NS), ("ssv", SSV_NS), ("osp", OSP_NS),
                       ("oms", OMS_NS)):
        ET.register_namespace(prefix, ns)
    if closed_loop and six_dof:
        raise ValueError("closed_loop.ssp is translation-only (no six_dof)")
    scenario = scenario or (SSP6_SCENARIO if six_dof else SSP_SCENARIO)
    # instance -> FMU (descent6.ssp: two more atmosphere instances)
    fmu_of = ({c: c for c in element_order(fmu_dir)} | ({CONTROLLER: CONTROLLER} if closed_loop else {})
              | (SIX_DOF_INSTANCES if six_dof else {}))
    mds = {i: read_model_description(str(fmu_dir / f"{c}.fmu")) for i, c in fmu_of.items()}
    variables = {c: {v.name: v for v in md.modelVariables} for c, md in mds.items()}
    extra = {}
    if closed_loop:
        scenario, extra = closed_loop_case(variables, design)
    params = bindings({c: variables[c] for c in COMPONENTS}, design, scenario)
    for c, values in extra.items():
        params.setdefault(c, {}).update(values)
    params.update({i: params[c] for i, c in fmu_of.items() if i not in params and c in params})
    connections_ = CONNECTIONS6 if six_dof else CONNECTIONS + (CLOSED_LOOP_CONNECTIONS if closed_loop else [])
    used = {}
    for a, ao, b, bi in connections_:
        used.setdefault(a, set()).add(ao)
        used.setdefault(b, set()).add(bi)

    name = "closed_loop" if closed_loop else "descent6" if six_dof else "descent"
    root = ET.Element(_q(SSD_NS, "SystemStructureDescription"), version="1.0", name=name)
    system = ET.SubElement(root, _q(SSD_NS, "System"), name=name, description=(
        f"closed-loop flare: atmosphere, rotor, body and controller ({CLOSED_LOOP_LAW} law, nominal sensors "
        f"and servo) from the no-flare descent at {CLOSED_LOOP_START_M:g} m" if closed_loop else
        ("six-degree-of-freedom" if six_dof else "axial") + " autorotative descent: atmosphere, rotor, body "
        "(GA design from 2500 m, 5 % heavier, deployed at 4 s, no flare)"))
    elements = ET.SubElement(system, _q(SSD_NS, "Elements"))
    for c, fmu in fmu_of.items():
        comp = ET.SubElement(elements, _q(SSD_NS, "Component"), name=c,
                             type="application/x-fmu-sharedlibrary", source=f"resources/{fmu}.fmu")
        conns = ET.SubElement(comp, _q(SSD_NS, "Connectors"))
        for v in mds[c].modelVariables:  # model-description order, only the connected ones
            if v.name not in used.get(c, ()) or v.causality not in ("input", "output"):
                continue
            con = ET.SubElement(conns, _q(SSD_NS, "Connector"), name=v.name, kind=v.causality)
            attrs = {"unit": v.unit} if v.type == "Real" and getattr(v, "unit", None) else {}
            ET.SubElement(con, _q(SSC_NS, TYPE_TAG[v.type]), attrs)
        if params.get(c):
            pbs = ET.SubElement(comp, _q(SSD_NS, "ParameterBindings"))
            pb = ET.SubElement(pbs, _q(SSD_NS, "ParameterBinding"))
            pvs = ET.SubElement(pb, _q(SSD_NS, "ParameterValues"))
            ps = ET.SubElement(pvs, _q(SSV_NS, "ParameterSet"), version="1.0", name=PARAMETER_SET)
            plist = ET.SubElement(ps, _q(SSV_NS, "Parameters"))
            for name, value in params[c].items():
                tag = TYPE_TAG[variables[c][name].type]
                p = ET.SubElement(plist, _q(SSV_NS, "Parameter"), name=name)
                ET.SubElement(p, _q(SSV_NS, tag), value=_value(tag, value))
    connections = ET.SubElement(system, _q(SSD_NS, "Connections"))
    for a, ao, b, bi in connections_:
        for comp, name in ((a, ao), (b, bi)):
            if name not in variables[comp]:
                raise SystemExit(f"{comp}.fmu has no variable {name!r}")
        ET.SubElement(connections, _q(SSD_NS, "Connection"), startElement=a, startConnector=ao,
                      endElement=b, endConnector=bi)
    # OMSimulator takes the system type (weakly coupled, its fixed-step master) only from this
    # annotation, the first ssc:Annotation of the System (SSP 1.0: the
    # System's Annotations come after its Connections)
    sys_ann = ET.SubElement(ET.SubElement(system, _q(SSD_NS, "Annotations")), _q(SSC_NS, "Annotation"),
                            type="org.openmodelica")
    sim_info = ET.SubElement(ET.SubElement(sys_ann, _q(OMS_NS, "Annotations")),
                             _q(OMS_NS, "SimulationInformation"))
    step, stop = (CLOSED_LOOP_STEP, CLOSED_LOOP_STOP) if closed_loop else (BASE_STEP, STOP_TIME)
    ET.SubElement(sim_info, _q(OMS_NS, "FixedStepMaster"), description="oms-ma",
                  stepSize=f"{step:g}", relativeTolerance="0.0001")
    units = ET.SubElement(root, _q(SSD_NS, "Units"))  # SSP 1.0 order: System, Units, DefaultExperiment
    for name, exponents in sorted(unit_definitions(mds, used).items()):
        u = ET.SubElement(units, _q(SSC_NS, "Unit"), name=name)
        ET.SubElement(u, _q(SSC_NS, "BaseUnit"), exponents)
    experiment = ET.SubElement(root, _q(SSD_NS, "DefaultExperiment"), startTime="0",
                               stopTime=f"{stop:g}")
    annotations = ET.SubElement(experiment, _q(SSD_NS, "Annotations"))
    ann = ET.SubElement(annotations, _q(SSC_NS, "Annotation"), type="com.opensimulationplatform")
    alg = ET.SubElement(ann, _q(OSP_NS, "Algorithm"))
    ET.SubElement(alg, _q(OSP_NS, "FixedStepAlgorithm"), baseStepSize=f"{step:g}")
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def build_ssp(fmu_dir: Path = ROOT / "fmus", out: Path | None = None, closed_loop: bool = False,
              six_dof: bool = False) -> Path:
    """fmus/descent.ssp, with ``closed_loop`` fmus/closed_loop.ssp (controller.fmu wired in), with
    ``six_dof`` fmus/descent6.ssp."""
    fmu_dir = Path(fmu_dir)
    default = "closed_loop.ssp" if closed_loop else "descent6.ssp" if six_dof else "descent.ssp"
    out = Path(out) if out is not None else fmu_dir / default
    entries = {"SystemStructure.ssd": build_ssd(fmu_dir, closed_loop=closed_loop, six_dof=six_dof)}
    for c in COMPONENTS + ((CONTROLLER,) if closed_loop else ()):
        entries[f"resources/{c}.fmu"] = (fmu_dir / f"{c}.fmu").read_bytes()
    _write_zip(out, entries)  # sorted, fixed timestamps: byte-identical rebuilds
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmus", type=Path, default=ROOT / "fmus", help="directory of the component FMUs")
    p.add_argument("--out", type=Path, default=None,
                   help="output .ssp (default FMUS/descent.ssp, with --closed-loop FMUS/closed_loop.ssp, "
                        "with --six-dof FMUS/descent6.ssp)")
    p.add_argument("--closed-loop", action="store_true",
                   help="build closed_loop.ssp: the three FMUs and controller.fmu (issue 28)")
    p.add_argument("--six-dof", action="store_true",
                   help="build descent6.ssp: body.fmu in six degrees of freedom (CONNECTIONS6)")
    a = p.parse_args(argv)
    path = build_ssp(a.fmus, a.out, closed_loop=a.closed_loop, six_dof=a.six_dof)
    print(f"built {path} ({path.stat().st_size / 1e6:.2f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
