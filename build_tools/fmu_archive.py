"""The archive of a native FMU: units, type definitions, the model description's serialisation and the
deterministic zip (build_tools/build_fmus.py; once part of the pythonfmu builder, which is gone with the
pythonfmu descent.fmu, issue 30).

* ``unit_definitions`` / ``type_definitions``: ``<UnitDefinitions>`` (SI base-unit exponents, display
  units) and ``<TypeDefinitions>`` (``Dimensionless.<type>`` for FMI 2.0 Integer, Boolean and String
  variables, which carry no unit attribute);
* ``_write_zip``: entries sorted, fixed timestamps (1980-01-01) and permissions (0644), deflate level 9,
  so a rebuild is byte-identical (with the same zlib); the guid / instantiation token is a uuid5 in
  ``GUID_NAMESPACE`` of the content.
"""
from __future__ import annotations

import math
import os
import uuid
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

ZIP_DATE = (1980, 1, 1, 0, 0, 0)
GUID_NAMESPACE = uuid.UUID("6f0c3d64-5b0e-4d8e-9a55-2a7c1f3e9b10")  # fixed: guid = uuid5(this, content)

DEG = math.pi / 180.0
# unit name -> SI base-unit exponents (FMI 2.0 <BaseUnit>) and the factor to SI where not 1
UNITS = {
    "1": {}, "s": {"s": 1}, "m": {"m": 1}, "m2": {"m": 2}, "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2}, "kg": {"kg": 1}, "kg/m3": {"kg": 1, "m": -3},
    "kg.m2": {"kg": 1, "m": 2}, "K": {"K": 1}, "Pa": {"kg": 1, "m": -1, "s": -2},
    "Pa.s": {"kg": 1, "m": -1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2}, "W": {"kg": 1, "m": 2, "s": -3}, "J": {"kg": 1, "m": 2, "s": -2},
    "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1}, "rad/s2": {"rad": 1, "s": -2},
    "kg/m4": {"kg": 1, "m": -4}, "N/s": {"kg": 1, "m": 1, "s": -3}, "N.s/m": {"kg": 1, "s": -1},
    "N/m": {"kg": 1, "s": -2}, "N.m/rad": {"kg": 1, "m": 2, "s": -2, "rad": -1}, "1/rad": {"rad": -1},
    # controller.fmu (the closed loop's figures as its datasheets and tuning state them)
    "Hz": {"s": -1}, "1/s": {"s": -1}, "1/s2": {"s": -2}, "deg": {"rad": 1, "factor": DEG},
    "deg/s": {"rad": 1, "s": -1, "factor": DEG}, "deg.s/m": {"rad": 1, "s": 1, "m": -1, "factor": DEG},
    "deg.s2/m": {"rad": 1, "s": 2, "m": -1, "factor": DEG},
    "deg/m": {"rad": 1, "m": -1, "factor": DEG},
    "deg.s/rad": {"s": 1, "factor": DEG},   # deg per rad/s: the angle units cancel to the factor
    "m/s2/sqrt(Hz)": None,   # m s^-3/2: not integer exponents, so no <BaseUnit>
}
BASE_UNIT_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
DISPLAY_UNITS = {"rad": ("deg", 180.0 / math.pi)}  # unit -> (display unit, factor); set on variables

def unit_definitions(used_units) -> ET.Element:
    """<UnitDefinitions> of the units used (SI base-unit exponents, display units), sorted."""
    units = ET.Element("UnitDefinitions")
    for unit in sorted(used_units):
        u = ET.SubElement(units, "Unit", name=unit)
        exps = UNITS[unit]
        if exps is not None:
            attrs = {k: str(exps[k]) for k in BASE_UNIT_ORDER if k in exps}
            if "factor" in exps:
                attrs["factor"] = f"{exps['factor']:.17g}"
            ET.SubElement(u, "BaseUnit", attrs)
        if unit in DISPLAY_UNITS:
            du, factor = DISPLAY_UNITS[unit]
            ET.SubElement(u, "DisplayUnit", name=du, factor=f"{factor:.16g}")
    return units


def type_definitions(used_types) -> ET.Element:
    """<TypeDefinitions>: Dimensionless.<type> for the FMI 2.0 Integer, Boolean and String variables."""
    types = ET.Element("TypeDefinitions")
    for tag in sorted(used_types):
        st = ET.SubElement(types, "SimpleType", name=f"Dimensionless.{tag}",
                           description=f"dimensionless {tag}, unit 1 (FMI 2.0 {tag} variables "
                                       "carry no unit attribute)")
        ET.SubElement(st, tag, **({"quantity": "Dimensionless"} if tag == "Integer" else {}))
    return types


def _serialize(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n"


def _write_zip(path: Path, entries: dict[str, bytes]) -> None:
    """Sorted entries, fixed timestamps and permissions; written atomically."""
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as zf:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3
            info.external_attr = 0o100644 << 16
            zf.writestr(info, entries[name], compresslevel=9)
    os.replace(tmp, path)
