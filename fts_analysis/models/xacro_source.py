"""xacro files as robot makers publish them, expanded without ROS by the ``xacro`` package.

Everything xacro does works (includes, macros, arguments and their defaults, ``xacro.load_yaml``),
with ``$(find NAME)`` answered by case/packages.py (package.xml upward from the xacro file,
ROS_PACKAGE_PATH, AMENT_PREFIX_PATH, folder names) instead of a ROS install. An expansion
error is a CaseError naming the file and, where it can be found, the line.
"""

from __future__ import annotations

import contextlib
from pathlib import Path

from fts_analysis.case.packages import find_package
from fts_analysis.errors import CaseError, clip


def is_xacro(path: str | Path) -> bool:
    """A file xacro must expand: ``.xacro`` (``.urdf.xacro`` too)."""
    return str(path).endswith(".xacro")


@contextlib.contextmanager
def _ros_free_find(start: Path, where: str):
    """xacro's ``$(find NAME)`` through find_package while the expansion runs."""
    from xacro import substitution_args  # xacro (about 0.1 s): only xacro files load it

    def find(name: str) -> str:
        folder, tried = find_package(name, start)
        if folder is None:
            raise CaseError(f"{where}: $(find {name}): package '{name}' not found (looked in: "
                            f"{'; '.join(tried)})", key="robot.urdf")
        return str(folder)

    saved = substitution_args._eval_find
    substitution_args._eval_find = find
    try:
        yield
    finally:
        substitution_args._eval_find = saved


def expand_xacro(path: Path, args: dict | None = None, shown_as: str | None = None) -> str:
    """The URDF text of xacro file ``path`` with arguments ``args`` {name: value}."""
    import xacro  # xacro (about 0.1 s): only xacro files load it

    where = f"case key 'robot.urdf' = '{shown_as or path}'"
    mappings = {str(k): str(v) for k, v in (args or {}).items()}
    with _ros_free_find(Path(path).resolve().parent, where):
        try:
            doc = xacro.process_file(str(path), mappings=mappings)
        except CaseError:
            raise
        except Exception as err:  # xacro raises XacroException, ExpatError, OSError, ...
            stack = list(getattr(xacro, "filestack", None) or [str(path)])
            raise CaseError(f"{where}: xacro expansion failed in {_location(stack[-1], err)}: "
                            f"{clip(' '.join(str(err).split()), 300)}",
                            key="robot.urdf") from None
    return doc.toxml()


def _location(file: str | None, err: Exception) -> str:
    """'FILE, line N': the parser's line, else the first line holding the failing expression."""
    file = file or "?"
    line = getattr(err, "lineno", None)
    if line is None:
        expression = getattr(err, "exc", None)
        text = str(err)
        marker = "when evaluating expression '"
        if marker in text:
            expression = text.split(marker, 1)[1].split("'", 1)[0]
        if isinstance(expression, str):
            try:
                lines = Path(file).read_text(encoding="utf-8").splitlines()
            except (OSError, UnicodeDecodeError):
                lines = []
            line = next((i + 1 for i, t in enumerate(lines) if expression in t), None)
    return f"{file}, line {line}" if line else file
