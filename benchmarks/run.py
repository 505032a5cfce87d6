"""Run the benchmarks and write one JSON file.

    python benchmarks/run.py [--only NAME ...] [--benchmark MODULE ...] [--out FILE.json]
                             [--quick] [--repeat N] [--root DIR] [--threads SETTING ...]
                             [--busy N] [--list]

Each benchmark module (benchmarks/bench_*.py, listed in BENCHMARKS) runs in a fresh process
per thread setting, ``shipped`` and ``OPENBLAS_NUM_THREADS=1`` (harness.py), with the
packages of ``--root`` (default: this checkout) on its path; the CLI benchmarks time
``python ROOT/cli.py ...`` as subprocesses. ``--only`` keeps the items whose name contains one
of the given strings (``--list`` prints them); ``--quick`` runs each item once, on smaller
grids where an item has a quick form (a check that everything runs, not numbers to quote);
``--busy N`` runs everything beside N busy-loop processes (the old "loaded" tables: on the
2-core machine, 2 take every core). The JSON holds the provenance and one record per item
and thread setting (harness.Recorder.add); a table of medians is printed at the end.
"""

from __future__ import annotations

import argparse
import importlib
import json
import statistics
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import harness  # noqa: E402

BENCHMARKS = {  # name: module. Only bench_commands needs nothing but cli.py.
    "commands": "bench_commands",
    "analyze": "bench_analyze",
    "simulation": "bench_simulation",
    "controller": "bench_controller",
    "planar_model": "bench_planar_model",
    "urdf_model": "bench_urdf_model",
    "urdf_loop": "bench_urdf_loop",
    "sweep": "bench_sweep",
    "tune": "bench_tune",
}


def items_of(benchmark: str) -> dict:
    return importlib.import_module(BENCHMARKS[benchmark]).ITEMS


def child(args) -> int:
    """One benchmark module under the thread setting of this process's environment."""
    module = importlib.import_module(BENCHMARKS[args.child])
    rec = harness.Recorder(args.child, args.threads, args.root, args.only, args.repeat,
                           args.quick, module.ITEMS)
    error = None
    try:
        module.run(rec)
    except Exception:  # noqa: BLE001 - recorded, and the parent carries on
        error = traceback.format_exc()
        print(error, file=sys.stderr)
    out = {"records": rec.records, "blas": harness.blas_info(), "error": error}
    Path(args.child_out).write_text(json.dumps(out, default=float))
    return 1 if error else 0


def selected(args) -> list[str]:
    names = args.benchmark or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        sys.exit(f"unknown benchmark {unknown}; known: {', '.join(BENCHMARKS)}")
    return [name for name in names
            if any(harness.wanted(item, items_of(name), args.only) for item in items_of(name))]


def table(records: list[dict]) -> str:
    lines = ["| benchmark | item | threads | wall median | CPU median | unit | load before -> "
             "after |", "|---|---|---|---|---|---|---|"]
    for r in records:
        wall = r["wall_summary"].get("median")
        cpu = r["cpu_summary"].get("median")
        counts = {k: v for k, v in r["extra"].items() if k in ("n_rhs", "points_per_second")}
        values = {k: v if isinstance(v, list) else [v] for k, v in counts.items()}
        note = "".join(f" {k} {statistics.median(v):.6g}" for k, v in values.items()
                       if v and None not in v)
        lines.append(f"| {r['benchmark']} | {r['name']}{note} | {r['threads']} | "
                     f"{'' if wall is None else f'{wall:.4g}'} | "
                     f"{'' if cpu is None else f'{cpu:.4g}'} | {r['unit']} | "
                     f"{r['load_before'][0]:.2f} -> {r['load_after'][0]:.2f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="*", help="items whose name contains one of these "
                        "(=NAME: that name exactly)")
    parser.add_argument("--benchmark", nargs="*", help=f"modules: {', '.join(BENCHMARKS)}")
    parser.add_argument("--out", help="JSON file (default benchmarks/results/DATE-COMMIT.json; "
                                      "'-': standard output)")
    parser.add_argument("--quick", action="store_true", help="each item once, small grids")
    parser.add_argument("--repeat", type=int, help="repeats of every item (else its own)")
    parser.add_argument("--root", type=Path, default=harness.ROOT,
                        help="the checkout to measure (its cli.py and packages)")
    parser.add_argument("--threads", nargs="*", default=list(harness.THREAD_SETTINGS),
                        choices=harness.THREAD_SETTINGS)
    parser.add_argument("--busy", type=int, default=0, help="busy-loop processes beside")
    parser.add_argument("--list", action="store_true", help="print the items and exit")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    parser.add_argument("--child-out", help=argparse.SUPPRESS)
    parser.add_argument("--threads-name", dest="threads_name", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    args.root = args.root.resolve()
    if args.child:
        args.threads = args.threads_name
        return child(args)
    if args.list:
        for name in args.benchmark or BENCHMARKS:
            for item, what in items_of(name).items():
                what = what if isinstance(what, str) else (
                    what.get("target", "") + (" (optional: run when named)"
                                              if what.get("optional") else ""))
                print(f"{name:13s} {item:58s} {what}")
        return 0
    document = {"schema": harness.SCHEMA, "command": [sys.executable, *sys.argv],
                **harness.provenance(args.root), "quick": args.quick, "busy_loops": args.busy,
                "thread_settings": args.threads, "blas": {}, "results": [], "errors": []}
    out = args.out or str(HERE / "results" / (
        time.strftime("%Y%m%d-%H%M%S-") + (document["git"]["commit"] or "nogit")[:10] + ".json"))
    busy = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
            for _ in range(args.busy)]
    try:
        with tempfile.TemporaryDirectory(prefix="fts-bench-") as tmp:
            shim = Path(tmp) / "shim"
            shim.mkdir()
            for name in selected(args):
                for setting in args.threads:
                    env = harness.checkout_environment(
                        args.root, harness.thread_environment(setting), shim)
                    result_file = Path(tmp) / f"{name}-{len(document['results'])}.json"
                    command = [sys.executable, str(HERE / "run.py"), "--child", name,
                               "--threads-name", setting, "--child-out", str(result_file),
                               "--root", str(args.root)]
                    command += ["--only", *args.only] if args.only else []
                    command += ["--repeat", str(args.repeat)] if args.repeat else []
                    command += ["--quick"] if args.quick else []
                    print(f"# {name} [{setting}] load {harness.load()}", file=sys.stderr,
                          flush=True)
                    done = subprocess.run(command, env=env)
                    if not result_file.exists():
                        document["errors"].append({"benchmark": name, "threads": setting,
                                                   "error": f"exit {done.returncode}"})
                        continue
                    part = json.loads(result_file.read_text())
                    document["results"] += part["records"]
                    document["blas"][setting] = part["blas"]
                    if part["error"]:
                        document["errors"].append({"benchmark": name, "threads": setting,
                                                   "error": part["error"]})
    finally:
        for process in busy:
            process.kill()
            process.wait()
    harness.write_json(out, document)
    print(table(document["results"]), file=sys.stderr if out == "-" else sys.stdout)
    for error in document["errors"]:
        print(f"ERROR {error['benchmark']} [{error['threads']}]: "
              f"{error['error'].strip().splitlines()[-1]}", file=sys.stderr)
    if out != "-":
        print(f"wrote {out}", file=sys.stderr)
    return 1 if document["errors"] else 0


if __name__ == "__main__":
    sys.exit(main())
