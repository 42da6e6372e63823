"""Edits of a model file's XML (URDF or SDF) the robot loader needs: the
link inertias scaled (``link_mass_scale``), the collision geometry dropped,
relative mesh paths made absolute for a model parsed from a string, and the
effort limits and package:// URLs the file names."""

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from drake_admittance.plant.robot_description import FORMATS, RobotDescription

_PACKAGE_URL = re.compile(r"package://([^/\s\"'<>]+)/")


def check_model_file(description: RobotDescription, fields: dict) -> Path:
    path = Path(description.file)
    if path.suffix.lower() not in FORMATS:
        raise ValueError(
            f"{fields['file']}: '{path.name}' is not a model file Drake reads here; "
            f"use {' or '.join(FORMATS)}")
    if not path.is_file():
        raise ValueError(f"{fields['file']}: no such file: {path}")
    for name, folder in description.packages.items():
        if not Path(folder).is_dir():
            raise ValueError(f"{fields['packages']}.{name}: no such folder: {folder}")
    text = re.sub(r"<!--.*?-->", "", path.read_text(encoding="utf-8", errors="replace"),
                  flags=re.S)
    _check_world_joints(text, fields)
    for package in sorted(set(_PACKAGE_URL.findall(text))):
        if package not in description.packages:
            raise ValueError(
                f"{fields['packages']}: the model refers to package://{package}/ but "
                f"packages has no entry '{package}' (give packages: {{{package}: <folder>}})")
    return path


def _check_world_joints(text: str, fields: dict) -> None:
    """A joint from the world in the file must be a weld: Drake leaves a
    URDF ``floating`` joint's child a free body (with a warning), which
    this package would weld silently."""
    try:
        root = _xml_root(text)
    except ET.ParseError:
        return  # Drake's parser reports it
    for joint in root.iter("joint"):
        parent = joint.find("parent")
        name = parent.get("link") if parent is not None and parent.get("link") else (
            parent.text.strip() if parent is not None and parent.text else "")
        kind = joint.get("type", "")
        if name == "world" and kind not in ("fixed", "weld"):
            raise ValueError(
                f"{fields['base_link']}: the model's joint '{joint.get('name')}' to the world "
                f"is {kind}; the base must be fixed (a floating or movable base is not "
                "supported)")


def _xml_root(text: str) -> ET.Element:
    ET.register_namespace("drake", "http://drake.mit.edu")
    return ET.fromstring(text)


def _absolute_uris(root: ET.Element, folder: Path) -> None:
    """Relative mesh paths of a model parsed from a string (which has no
    folder) made absolute against the model file's ``folder``."""
    for element in root.iter():
        if element.tag == "mesh" and element.get("filename"):
            value = element.get("filename")
            if "://" not in value and not Path(value).is_absolute():
                element.set("filename", str(folder / value))
        if element.tag == "uri" and element.text:
            value = element.text.strip()
            if "://" not in value and not Path(value).is_absolute():
                element.text = str(folder / value)


def _scale_inertials(root: ET.Element, fmt: str, factor_of: dict[str, float]) -> None:
    """Multiplies each link's mass and rotational inertia (about its centre
    of mass, as both formats write it) by its factor; the centres of mass
    stay. URDF: ``<inertial><mass value>`` and ``<inertia ixx= ...>``; SDF:
    ``<inertial><mass>`` and ``<inertia><ixx>...``."""
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    links = root.iter("link")
    for link in links:
        s = factor_of.get(link.get("name"))
        inertial = link.find("inertial")
        if s is None or inertial is None:
            continue
        mass = inertial.find("mass")
        inertia = inertial.find("inertia")
        if fmt == "urdf":
            if mass is not None:
                mass.set("value", repr(float(mass.get("value")) * s))
            if inertia is not None:
                for key in keys:
                    if inertia.get(key) is not None:
                        inertia.set(key, repr(float(inertia.get(key)) * s))
        else:
            if mass is not None and mass.text is not None:
                mass.text = repr(float(mass.text) * s)
            if inertia is not None:
                for key in keys:
                    element = inertia.find(key)
                    if element is not None and element.text is not None:
                        element.text = repr(float(element.text) * s)


def _drop_collisions(root: ET.Element) -> None:
    for link in root.iter("link"):
        for collision in link.findall("collision"):
            link.remove(collision)


def model_text(spec_or_path, fmt: str, *, scale_of: dict[str, float] | None = None,
               drop_collision: bool = False) -> str | None:
    """The model file's text with the link inertias scaled (``scale_of``:
    link name -> factor) and/or its collision geometry dropped, relative
    mesh paths made absolute; None when nothing changes (load the file)."""
    if not scale_of and not drop_collision:
        return None
    path = Path(spec_or_path)
    root = _xml_root(path.read_text(encoding="utf-8"))
    if scale_of:
        _scale_inertials(root, fmt, scale_of)
    if drop_collision:
        _drop_collisions(root)
    _absolute_uris(root, path.parent)
    return ET.tostring(root, encoding="unicode")


def file_effort_limits(path: Path, fmt: str) -> dict[str, float]:
    """Joint name -> the effort limit written in the file (inf: none)."""
    root = _xml_root(path.read_text(encoding="utf-8"))
    out = {}
    for joint in root.iter("joint"):
        name = joint.get("name")
        value = None
        if fmt == "urdf":
            limit = joint.find("limit")
            value = limit.get("effort") if limit is not None else None
        else:
            effort = joint.find("axis/limit/effort")
            value = effort.text if effort is not None else None
        try:
            limit_value = float(value) if value is not None else np.inf
        except ValueError:
            limit_value = np.inf
        out[name] = limit_value if limit_value > 0 else np.inf
    return out
