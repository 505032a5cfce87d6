"""Output files that never harm: checked before any work, written so a failure changes nothing.

- A regular file (or a new path) is written to a temporary file beside it, flushed, and renamed
  into place; on any error the temporary file is removed and the old file is untouched.
- A device, a pipe or ``/dev/stdout`` is written in place (a rename would replace it with a
  regular file); its write errors (``/dev/full``) are reported.
- A symlink is followed: its target is written, the link stays.
- A file or directory whose user-write bit is off is refused, even for root (whom the OS would
  let through), as is anything the OS says it cannot write (a read-only mount, /proc).

This is the one module of the library that touches files; the CLI calls it.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from fts_analysis.errors import OutputError


@dataclass(frozen=True)
class OutputTarget:
    """Where ``option`` writes: ``given`` as the user wrote it, ``path`` with symlinks
    followed, and whether it is written by temporary file and rename (``regular``)."""

    option: str
    given: str
    path: Path
    regular: bool

    @property
    def where(self) -> str:
        return f"{self.option} '{self.given}'"


def _why(err: OSError) -> str:
    return err.strerror or str(err)


def _writable(path: Path, mode: int) -> bool:
    """The user may write ``path``: its user-write bit is on and the OS agrees."""
    return bool(mode & stat.S_IWUSR) and os.access(path, os.W_OK)


def output_target(option: str, given: str | os.PathLike) -> OutputTarget:
    """Check an output path before any work is done; OutputError says what is wrong."""
    text = os.fspath(given)
    where = f"{option} '{text}'"
    if not text or "\0" in text:
        raise OutputError(f"{where}: expected a file path", key=option)
    try:
        info = os.stat(text)  # follows symlinks, also /dev/stdout's /proc/self/fd/1
    except FileNotFoundError:
        info = None
    except OSError as err:
        raise OutputError(f"{where}: cannot use this path ({_why(err)})", key=option) from None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise OutputError(f"{where} is a directory; expected the path of a file", key=option)
    if info is not None and not stat.S_ISREG(info.st_mode):  # a device, pipe or socket
        if not os.access(text, os.W_OK):
            raise OutputError(f"{where}: this device or pipe cannot be written", key=option)
        return OutputTarget(option, text, Path(text), regular=False)
    path = Path(os.path.realpath(text))  # a symlink is followed: its target is replaced
    if info is not None and not _writable(path, info.st_mode):
        raise OutputError(f"{where}: the file is read-only (mode {stat.filemode(info.st_mode)});"
                          " expected a file you may write (chmod u+w it, or choose another "
                          "path); it was left as it is", key=option)
    _check_folder(where, option, path.parent)
    return OutputTarget(option, text, path, regular=True)


def _check_folder(where: str, option: str, folder: Path) -> None:
    """The nearest existing folder of ``folder`` must be a directory the user may write, and
    a file must be creatable there (catches read-only mounts, /proc and /sys)."""
    existing = folder
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{where}: '{existing}' is not a directory", key=option)
    info = os.stat(existing)
    if not _writable(existing, info.st_mode):
        raise OutputError(f"{where}: the directory '{existing}' is read-only (mode "
                          f"{stat.filemode(info.st_mode)}); expected a directory you may "
                          "write", key=option)
    if existing == folder:
        try:
            fd, probe = tempfile.mkstemp(dir=folder, prefix=".fts-probe.")
        except OSError as err:
            raise OutputError(f"{where}: cannot create a file in '{folder}' ({_why(err)})",
                              key=option) from None
        os.close(fd)
        os.unlink(probe)


def write_output(target: OutputTarget, write: Callable, by_path: bool = False) -> None:
    """Let ``write`` fill a binary file object for ``target`` (see the module docstring).

    With ``by_path``, ``write`` gets a file path instead (the temporary file's, or the
    device's own), for writers that open files themselves.
    """
    if not target.regular:
        _write_in_place(target, write, by_path)
        return
    try:
        target.path.parent.mkdir(parents=True, exist_ok=True)
        # a short random name beside the target (its own name may be 255 bytes, the limit)
        fd, tmp = tempfile.mkstemp(dir=target.path.parent, prefix=".fts-",
                                   suffix=".tmp")
    except OSError as err:
        raise OutputError(f"{target.where}: cannot create a file in '{target.path.parent}' "
                          f"({_why(err)})", key=target.option) from None
    try:
        with os.fdopen(fd, "wb") as handle:
            if by_path:
                write(Path(tmp))
            else:
                write(handle)
                handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, _mode_for(target.path))
        os.replace(tmp, target.path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        raise OutputError(f"{target.where}: writing failed ({_why(err)}); the old file, if "
                          "any, is unchanged", key=target.option) from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _write_in_place(target: OutputTarget, write: Callable, by_path: bool) -> None:
    sys.stdout.flush()  # /dev/stdout: what was printed so far comes first
    try:
        if by_path:
            write(target.path)
            return
        with open(target.path, "wb") as handle:
            write(handle)
    except OSError as err:
        raise OutputError(f"{target.where}: writing failed ({_why(err)})",
                          key=target.option) from None


def _mode_for(path: Path) -> int:
    """An existing file keeps its permissions; a new one gets 0666 less the umask."""
    try:
        return stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask
