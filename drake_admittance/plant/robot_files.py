"""The files a robot description needs, as bytes, so that a task can carry
them to a machine that does not share the driver's disk, and their
materialization there.

    files = robot_files(scenario.plant.robot)        # driver: {relative path: bytes}
    ...                                              # the transport's business
    robot = materialize_robot(scenario.plant.robot, files, workdir)   # worker
    scenario.plant.robot = robot                     # (and nominal_plant.robot)

:func:`robot_files` lists the model file and every file it references:
URDF ``<mesh filename>`` and SDF ``<uri>`` (relative, absolute, or
``package://NAME/...`` through the description's ``packages``), and what
those reference in turn (an .obj's ``mtllib`` and the .mtl's texture maps,
a .gltf's buffers and images). Keys are relative POSIX paths:

- ``model/<path>``: the model file and the files under its folder, at their
  path relative to it;
- ``packages/<NAME>/<path>``: files of package NAME;
- ``external/<absolute path>``: any other file; the model file's reference to
  it is rewritten to the relative path of its copy.

A shipped robot name needs no files (every worker has the package's
models): ``robot_files("baxter") == {}`` and :func:`materialize_robot`
returns the name unchanged.
"""

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path, PurePosixPath

from drake_admittance.plant.robot_description import RobotDescription, resolve_description

_PACKAGE = re.compile(r"^package://([^/]+)/(.*)$")


def _references(path: Path) -> list[str]:
    """The file references written in one file (model, .obj, .mtl, .gltf)."""
    suffix = path.suffix.lower()
    text = path.read_text(encoding="utf-8", errors="replace")
    if suffix in (".urdf", ".sdf", ".xml"):
        root = ET.fromstring(text)
        out = [e.get("filename") for e in root.iter("mesh") if e.get("filename")]
        out += [e.text.strip() for e in root.iter("uri") if e.text and e.text.strip()]
        return out
    if suffix == ".obj":
        return [line.split(None, 1)[1].strip() for line in text.splitlines()
                if line.startswith("mtllib ") and len(line.split(None, 1)) > 1]
    if suffix == ".mtl":
        return [line.split()[-1] for line in text.splitlines()
                if line.strip().startswith(("map_", "bump", "disp", "decal", "norm"))
                and len(line.split()) > 1]
    if suffix == ".gltf":
        data = json.loads(text)
        uris = [item.get("uri") for key in ("buffers", "images") for item in data.get(key, [])]
        return [u for u in uris if u and not u.startswith("data:")]
    return []


def _resolve(reference: str, folder: Path, packages: dict[str, str]) -> Path | None:
    """The file a reference names (None: not a file reference, e.g. model://)."""
    match = _PACKAGE.match(reference)
    if match:
        root = packages.get(match.group(1))
        if root is None:
            raise ValueError(f"robot.packages: no entry for package://{match.group(1)}/")
        return Path(root) / match.group(2)
    if "://" in reference:
        return None if not reference.startswith("file://") else Path(reference[7:])
    return Path(reference) if Path(reference).is_absolute() else folder / reference


def _key(path: Path, model_dir: Path, packages: dict[str, str]) -> str:
    path = path.resolve()
    for name, root in packages.items():
        root = Path(root).resolve()
        if path.is_relative_to(root):
            return str(PurePosixPath("packages", name, *path.relative_to(root).parts))
    if path.is_relative_to(model_dir):
        return str(PurePosixPath("model", *path.relative_to(model_dir).parts))
    return str(PurePosixPath("external", *path.parts[1:]))


def robot_files(robot: str | RobotDescription) -> dict[str, bytes]:
    """The model file of ``robot`` and every file it references,
    recursively: {relative path: content} (see the module docstring).
    Raises ValueError naming a referenced file that is missing."""
    if isinstance(robot, str):
        return {}
    description = resolve_description(robot)
    model = Path(description.file).resolve()
    model_dir = model.parent
    packages = {k: str(Path(v).resolve()) for k, v in description.packages.items()}
    files: dict[str, bytes] = {}
    rewrites: dict[str, str] = {}
    stack = [model]
    while stack:
        path = stack.pop()
        key = _key(path, model_dir, packages)
        if key in files:
            continue
        if not path.is_file():
            raise ValueError(f"robot.file: {model} refers to {path}, which does not exist")
        files[key] = path.read_bytes()
        for reference in _references(path):
            target = _resolve(reference, path.parent, packages)
            if target is None:
                continue
            target_key = _key(target, model_dir, packages)
            if path == model and target_key.startswith("external/"):
                rewrites[reference] = "../" + target_key
            stack.append(target)
    if rewrites:
        key = _key(model, model_dir, packages)
        text = files[key].decode("utf-8")
        for old, new in rewrites.items():
            text = text.replace(f'"{old}"', f'"{new}"').replace(f">{old}<", f">{new}<")
        files[key] = text.encode("utf-8")
    return files


def materialize_robot(robot: str | RobotDescription, files: dict[str, bytes],
                      directory: str | Path) -> str | RobotDescription:
    """Writes ``files`` (from :func:`robot_files`) under ``directory`` and
    returns ``robot`` pointing there: its ``file`` the copy of the model, its
    ``packages`` the copies' folders. A shipped name is returned as it is."""
    if isinstance(robot, str):
        return robot
    root = Path(directory)
    for key, content in files.items():
        parts = PurePosixPath(key).parts
        if PurePosixPath(key).is_absolute() or ".." in parts:
            raise ValueError(f"robot files: refusing the path {key!r}")
        path = root.joinpath(*parts)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)
    description = resolve_description(robot)
    model = Path(description.file).resolve()
    packages = {k: str(Path(v).resolve()) for k, v in description.packages.items()}
    model_key = _key(model, model.parent, packages)
    out = resolve_description(description)
    out.file = str(root.joinpath(*PurePosixPath(model_key).parts))
    out.packages = {name: str(root / "packages" / name) for name in description.packages}
    return out


def scenario_robot_files(scenario) -> dict[str, bytes]:
    """:func:`robot_files` of a scenario's ``plant.robot`` and, if set,
    ``nominal_plant.robot`` (which must be the same robot)."""
    return robot_files(scenario.plant.robot)


def materialize_scenario_robots(scenario, files: dict[str, bytes], directory) -> None:
    """Points the scenario's ``plant.robot`` and ``nominal_plant.robot`` at
    the files written under ``directory`` (in place)."""
    robot = materialize_robot(scenario.plant.robot, files, directory)
    scenario.plant.robot = robot
    if scenario.nominal_plant is not None:
        scenario.nominal_plant.robot = robot
