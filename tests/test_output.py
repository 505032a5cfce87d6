"""Output files: temporary file and rename for regular files only, refusals before any work."""

import os
import stat

import pytest

from fts_analysis.errors import OutputError
from fts_analysis.output import output_target, write_output


def _write_bytes(data: bytes):
    return lambda handle: handle.write(data)


def _temporary_files(folder):
    return [p for p in folder.iterdir() if p.name.startswith(".")]


def test_a_regular_file_is_replaced_whole_and_keeps_its_mode(tmp_path):
    path = tmp_path / "table.csv"
    path.write_text("old")
    path.chmod(0o640)
    write_output(output_target("--csv", path), _write_bytes(b"new"))
    assert path.read_text() == "new"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert _temporary_files(tmp_path) == []


def test_an_error_while_writing_leaves_the_old_file_and_no_temporary_file(tmp_path):
    path = tmp_path / "table.csv"
    path.write_text("old")

    def fails(handle):
        handle.write(b"half a table")
        raise OSError(28, "No space left on device")

    with pytest.raises(OutputError, match="No space left on device"):
        write_output(output_target("--csv", path), fails)
    assert path.read_text() == "old"
    assert _temporary_files(tmp_path) == []


def test_a_bug_in_the_writer_also_removes_the_temporary_file(tmp_path):
    path = tmp_path / "figure.svg"

    def fails(handle):
        raise ZeroDivisionError

    with pytest.raises(ZeroDivisionError):
        write_output(output_target("--plot", path), fails)
    assert not path.exists() and _temporary_files(tmp_path) == []


def test_a_file_without_its_user_write_bit_is_refused_even_for_root(tmp_path):
    path = tmp_path / "report.html"
    path.write_text("old")
    path.chmod(0o444)
    assert os.access(path, os.W_OK) == (os.geteuid() == 0)  # root: the OS would allow it
    with pytest.raises(OutputError, match=r"read-only \(mode -r--r--r--\)"):
        output_target("--output", path)
    assert path.read_text() == "old"


def test_a_folder_without_its_user_write_bit_is_refused(tmp_path):
    (tmp_path / "locked").mkdir()
    (tmp_path / "locked").chmod(0o555)
    with pytest.raises(OutputError, match="directory .* is read-only"):
        output_target("-o", tmp_path / "locked" / "x.svg")


def test_a_directory_is_refused(tmp_path):
    with pytest.raises(OutputError, match="is a directory"):
        output_target("-o", tmp_path)


def test_a_symlink_is_followed_not_replaced(tmp_path):
    target = tmp_path / "real.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    write_output(output_target("--csv", link), _write_bytes(b"new"))
    assert link.is_symlink() and target.read_text() == "new"


def test_a_device_is_written_in_place(tmp_path):
    link = tmp_path / "null.csv"
    link.symlink_to(os.devnull)
    target = output_target("--csv", link)
    assert not target.regular
    write_output(target, _write_bytes(b"rows"))
    assert link.is_symlink() and stat.S_ISCHR(os.stat(os.devnull).st_mode)


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_dev_full_reports_its_write_error():
    with pytest.raises(OutputError, match="No space left on device"):
        write_output(output_target("--csv", "/dev/full"), _write_bytes(b"x" * 100_000))


def test_a_missing_folder_is_created(tmp_path):
    path = tmp_path / "new" / "deeper" / "r.html"
    write_output(output_target("-o", path), _write_bytes(b"<html>"))
    assert path.read_bytes() == b"<html>"
