"""ROS packages found as ROS finds them, for ``package://NAME/...`` and xacro's ``$(find NAME)``.

A package is the folder of a ``package.xml`` whose ``<name>`` is NAME (its folder may be named
otherwise: ``Universal_Robots_ROS2_Description`` holds ``ur_description``). In this order:
1. a ``package.xml`` in the starting folder (the case file's, or the xacro file's) or one of
   its parents; folders below them are not searched;
2. the entries of ``ROS_PACKAGE_PATH`` (ROS 1), searched recursively; as rospkg does, the
   search does not descend into a package, nor into folders holding ``CATKIN_IGNORE``,
   ``COLCON_IGNORE`` or ``AMENT_IGNORE``, nor hidden ones;
3. the entries of ``AMENT_PREFIX_PATH`` (ROS 2): PREFIX/share/NAME;
4. the folder-name rule: a ``ROS_PACKAGE_PATH`` entry named NAME, or a folder NAME in one.
Nothing is downloaded; ``tried`` lists every place looked at, for the message.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from pathlib import Path

IGNORE_MARKERS = ("CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE")
MAX_WALK_FOLDERS = 20_000  # folders one ROS_PACKAGE_PATH entry may hold before the search stops


def package_name(folder: Path) -> str | None:
    """The ``<name>`` of ``folder/package.xml`` (None: no readable package.xml)."""
    try:
        root = ElementTree.parse(folder / "package.xml").getroot()
    except (ElementTree.ParseError, OSError):
        return None
    name = root.find("name")
    return name.text.strip() if name is not None and name.text else None


def package_above(name: str, start: Path, tried: list | None = None) -> Path | None:
    """The folder of package ``name`` when ``start`` or one of its parents is it (rule 1)."""
    tried = [] if tried is None else tried
    for folder in (start, *start.parents):
        if (folder / "package.xml").is_file():
            tried.append(f"{folder / 'package.xml'} (upward from {start})")
            if package_name(folder) == name:
                return folder
    if not any("upward" in t for t in tried):
        tried.append(f"no package.xml in {start} or its parents")
    return None


def _walk(name: str, entry: Path, tried: list) -> Path | None:
    tried.append(f"{entry} (ROS_PACKAGE_PATH, recursively)")
    seen = 0
    for folder, subfolders, files in os.walk(entry, followlinks=True):
        seen += 1
        if seen > MAX_WALK_FOLDERS:
            tried.append(f"{entry}: stopped after {MAX_WALK_FOLDERS} folders")
            return None
        if "package.xml" in files:
            if package_name(Path(folder)) == name:
                return Path(folder)
            subfolders[:] = []  # rospkg does not look inside another package
            continue
        if any(marker in files for marker in IGNORE_MARKERS):
            subfolders[:] = []
            continue
        subfolders[:] = sorted(s for s in subfolders if not s.startswith("."))
    return None


def _entries(variable: str) -> list[Path]:
    return [Path(e) for e in os.environ.get(variable, "").split(os.pathsep) if e]


def find_package(name: str, start: Path | None = None) -> tuple[Path | None, list[str]]:
    """(the folder of package ``name`` or None, the places looked at, in order)."""
    tried: list[str] = []
    if start is not None:
        found = package_above(name, Path(start), tried)
        if found is not None:
            return found, tried
    for entry in _entries("ROS_PACKAGE_PATH"):
        if entry.is_dir():
            found = _walk(name, entry, tried)
            if found is not None:
                return found, tried
        else:
            tried.append(f"{entry} (ROS_PACKAGE_PATH, not a folder)")
    for prefix in _entries("AMENT_PREFIX_PATH"):
        share = prefix / "share" / name
        tried.append(f"{share} (AMENT_PREFIX_PATH)")
        if share.is_dir():
            return share, tried
    for entry in _entries("ROS_PACKAGE_PATH"):
        folder = entry if entry.name == name else entry / name
        tried.append(f"{folder} (folder name)")
        if folder.is_dir():
            return folder, tried
    return None, tried
