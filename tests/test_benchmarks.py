"""The benchmark harness runs and writes its JSON (no speed is asserted: benchmarks measure
speed, tests do not), and the package names the in-process benchmarks use still exist."""

import json
import subprocess
import sys
from pathlib import Path

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
sys.path.insert(0, str(BENCHMARKS))

import harness  # noqa: E402


def test_every_name_the_in_process_benchmarks_use_imports():
    import internals  # fails when a module path changed: update benchmarks/internals.py

    assert callable(internals.load_step) and callable(internals.general_loop)


def test_only_selects_by_substring_and_optional_items_only_when_named():
    items = {"simulate paper-L": "", "simulate paper-L general": {"optional": True},
             "analyze paper-L": ""}
    assert [n for n in items if harness.wanted(n, items, None)] == [
        "simulate paper-L", "analyze paper-L"]
    assert [n for n in items if harness.wanted(n, items, ["paper-L"])] == [
        "simulate paper-L", "analyze paper-L"]
    assert [n for n in items if harness.wanted(n, items, ["general"])] == [
        "simulate paper-L general"]
    assert [n for n in items if harness.wanted(n, items, ["=simulate paper-L"])] == [
        "simulate paper-L"]


def test_thread_settings_clear_the_blas_variables():
    base = {"OPENBLAS_NUM_THREADS": "4", "OMP_NUM_THREADS": "2", "HOME": "/root"}
    assert harness.thread_environment("shipped", base) == {"HOME": "/root"}
    assert harness.thread_environment("OPENBLAS_NUM_THREADS=1", base) == {
        "HOME": "/root", "OPENBLAS_NUM_THREADS": "1"}


def test_run_writes_one_json_with_provenance_and_records(tmp_path):
    out = tmp_path / "bench.json"
    listed = subprocess.run([sys.executable, str(BENCHMARKS / "run.py"), "--list"],
                            capture_output=True, text=True, check=True).stdout
    for item in ("analyze paper-L", "simulate paper-L", "sweep one-dof 1e6 --json",
                 "sweep paper-L 1000 pts --json"):
        assert f" {item} " in listed
    subprocess.run([sys.executable, str(BENCHMARKS / "run.py"), "--quick", "--only",
                    "=analyze one-dof", "--out", str(out)], capture_output=True, check=True)
    document = json.loads(out.read_text())
    assert document["schema"] == harness.SCHEMA and "dirty" in document["git"]
    assert {"python", "numpy", "scipy", "cpu", "cores", "blas"} <= document.keys()
    records = document["results"]
    assert [r["threads"] for r in records] == list(harness.THREAD_SETTINGS)
    for record in records:
        assert record["name"] == "analyze one-dof" and record["repeat"] == 1
        assert len(record["wall"]) == len(record["cpu"]) == 1 and record["wall"][0] > 0
        assert len(record["load_before"]) == 3 and record["extra"]["peak_rss_mb"] > 0
    assert not document["errors"]
