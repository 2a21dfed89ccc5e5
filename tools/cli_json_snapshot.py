"""Record the JSON every `shimmy` command prints for the default bike, and diff two recordings.

    python tools/cli_json_snapshot.py run OUT_DIR        # one JSON file per command (+ the exported files)
    python tools/cli_json_snapshot.py diff OLD_DIR NEW_DIR

Used to show that a refactoring leaves the command line's results unchanged: run it before and
after, then diff. Run times, versions and the temporary paths of a run are dropped before the
comparison (they differ between any two runs); everything else must be equal. The commands are
the fast variants (short durations, small grids); `report --quick` takes a few minutes.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# name -> arguments of `python -m analysis.cli`; {tmp} is a scratch folder of this run
COMMANDS = {
    "eig": ["eig", "--speeds", "1:10:1", "--json"],
    "eig-rigid": ["eig", "--rigid", "--json"],
    "hopf": ["hopf", "--json"],
    "simulate-reduced": ["simulate", "--speed", "15", "--duration", "20", "--json"],
    "simulate-multibody": ["simulate", "--model", "multibody", "--speed", "15", "--duration", "5", "--json"],
    "bifurcation": ["bifurcation", "--json", "--quiet"],
    "export-json": ["export", "--format", "json", "--out", "{tmp}/export-json"],
    "export-auto07p": ["export", "--format", "auto07p", "--out", "{tmp}/export-auto07p"],
    "scenario-downhill": ["scenario", "run", "downhill", "--json"],
    "sweep-frequency-map": ["sweep", "frequency-map", "--speeds", "12,16", "--k-betas", "4000,5000", "--json",
                            "--no-progress", "--workers", "1"],
    "hysteresis": ["hysteresis", "--accelerations", "1", "--json", "--no-progress"],
    "compare": ["compare", "--speeds", "15", "--parts", "linear", "--no-isolate", "--json"],
    "report-quick": ["report", "--quick", "--out", "{tmp}/report"],
}

# keys whose values differ between any two runs (wall-clock times, versions, paths of the scratch folder)
VOLATILE_KEYS = {"seconds", "wall_time_s", "run_time_s", "section_times_s", "version", "versions",
                 "elapsed_s", "timings", "run_times_s"}


def _scrub(obj):
    if isinstance(obj, dict):
        return {k: _scrub(v) for k, v in obj.items()
                if k not in VOLATILE_KEYS and not k.endswith(("wall_time_s", "worker_time_s"))}
    if isinstance(obj, list):
        return [_scrub(v) for v in obj]
    return obj


def _files_of(folder: Path) -> dict:
    """{relative path: parsed JSON or text} of the text files an export or report wrote."""
    out = {}
    for p in sorted(folder.rglob("*")):
        # figures and the report's prose (which quotes its run times) are left out
        if p.is_file() and p.suffix not in (".png", ".npz", ".html", ".md"):
            text = p.read_text(errors="replace")
            try:
                out[str(p.relative_to(folder))] = json.loads(text)
            except ValueError:
                out[str(p.relative_to(folder))] = text
    return out


ROOT = str(Path(__file__).resolve().parents[1])  # the checkout whose code runs: its paths become {root}


def _rooted(obj):
    if isinstance(obj, dict):
        return {k: _rooted(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_rooted(v) for v in obj]
    return obj.replace(ROOT, "{root}") if isinstance(obj, str) else obj


def _check_checkout(env) -> None:
    """Every package of this checkout imports from it (an installed copy elsewhere must not stand in
    for a module missing here)."""
    code = ("import importlib, pkgutil, sys\n"
            "for pkg in ('tyres', 'bikes', 'scenarios', 'analysis'):\n"
            "    m = importlib.import_module(pkg)\n"
            "    for info in pkgutil.walk_packages(m.__path__, pkg + '.'):\n"
            "        f = importlib.util.find_spec(info.name).origin or ''\n"
            "        if not f.startswith(sys.argv[1]): print(info.name, f)\n")
    r = subprocess.run([sys.executable, "-c", code, ROOT], capture_output=True, text=True, env=env)
    if r.returncode or r.stdout.strip():
        raise SystemExit(f"modules not from {ROOT}:\n{r.stdout}{r.stderr}")


def run(out_dir: Path, only: list[str] | None = None) -> int:
    out_dir.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    env["PYTHONPATH"] = ROOT + os.pathsep + env.get("PYTHONPATH", "")
    _check_checkout(env)
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, argv in COMMANDS.items():
            if only and name not in only:
                continue
            args = [a.replace("{tmp}", tmp) for a in argv]
            t0 = time.perf_counter()
            r = subprocess.run([sys.executable, "-m", "analysis.cli", *args], capture_output=True, text=True, env=env)
            took = time.perf_counter() - t0
            record = {"argv": argv, "returncode": r.returncode}
            try:
                record["stdout"] = json.loads(r.stdout)
            except ValueError:
                record["stdout_text"] = r.stdout.replace(tmp, "{tmp}")
            if r.returncode != 0:
                record["stderr_tail"] = r.stderr.strip().splitlines()[-3:]
                failures += 1
            folder = next((Path(a) for a in args if a.startswith(tmp)), None)
            if folder is not None and folder.exists():
                record["files"] = _files_of(folder)
            (out_dir / f"{name}.json").write_text(json.dumps(_rooted(record), indent=1, sort_keys=True))
            print(f"{name:22s} exit {r.returncode}  {took:7.1f} s", flush=True)
    return 1 if failures else 0


def diff(old: Path, new: Path) -> int:
    """Compare two recordings, volatile keys dropped; print the differing commands and paths."""
    import difflib

    bad = 0
    for f in sorted(set(p.name for p in old.glob("*.json")) | set(p.name for p in new.glob("*.json"))):
        a, b = old / f, new / f
        if not (a.exists() and b.exists()):
            print(f"{f}: only in {'new' if b.exists() else 'old'}")
            bad += 1
            continue
        ja = json.dumps(_scrub(json.loads(a.read_text())), indent=1, sort_keys=True).splitlines()
        jb = json.dumps(_scrub(json.loads(b.read_text())), indent=1, sort_keys=True).splitlines()
        if ja != jb:
            bad += 1
            lines = list(difflib.unified_diff(ja, jb, f"old/{f}", f"new/{f}", n=1, lineterm=""))
            print("\n".join(lines[:40]) + (f"\n... {len(lines) - 40} more lines" if len(lines) > 40 else ""))
        else:
            print(f"{f}: identical")
    print(f"{bad} differing file(s)")
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("run")
    p.add_argument("out", type=Path)
    p.add_argument("--only", nargs="*", help="command names (default: all)")
    p = sub.add_parser("diff")
    p.add_argument("old", type=Path)
    p.add_argument("new", type=Path)
    a = ap.parse_args(argv)
    return run(a.out, a.only) if a.what == "run" else diff(a.old, a.new)


if __name__ == "__main__":
    sys.exit(main())
