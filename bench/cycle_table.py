# SPDX-License-Identifier: MIT
"""Cycle counts and counters of the T&I test scenes, for comparing two versions
of the RTL cycle for cycle (a refactor must leave them alone; a pipeline change
moves them, and this says by how much).

Runs the random scenes of tb/tni/test_tni.py on its builds (BUILDS) in both
architectures, and its 5/10 watertight scene (8/15 boxes), every hit and step checked
against the model, and prints one line per run.  --json writes the table;
--compare OLD.json NEW.json prints both side by side and exits 1 if any run
differs.

    python bench/cycle_table.py [--json out.json] [--only two-default,...]
    python bench/cycle_table.py --compare before.json after.json
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


def runs():
    """name -> a function that makes (scene, rays, RtlConfig), as the tests do."""
    from tb.tni.test_tni import ARCHS, BUILDS, random_case, watertight_case

    out = {}
    for arch in ARCHS:
        for build in sorted(BUILDS):
            out[f"{arch}-{build}"] = lambda arch=arch, build=build: random_case(arch, build)
        out[f"{arch}-5-10-watertight"] = lambda arch=arch: watertight_case(arch)
    return out


def measure(only: list[str] | None) -> dict:
    from tb.tni.host import run_rays
    table = {}
    todo = {k: v for k, v in runs().items() if not only or k in only}
    for i, (name, make) in enumerate(todo.items()):
        t0 = time.time()
        scene, rays, cfg = make()
        with tempfile.TemporaryDirectory() as tmp:
            r = run_rays(scene, rays, cfg, Path(tmp))
        row = {"cycles": r.cycles, "mismatches": r.mismatches, "hit_mismatches": r.hit_mismatches,
               "trace_mismatches": r.trace_mismatches, "rule_errors": r.rule_errors, **r.counters}
        table[name] = row
        print(f"[{i + 1}/{len(todo)}] {name:24s} {r.cycles:8d} cycles  {r.counters['trv_passes']:6d} "
              f"passes  {r.mismatches} mismatches ({r.rule_errors} valid/ready rule)  "
              f"({time.time() - t0:.0f} s)", flush=True)
    return table


def compare(a: dict, b: dict) -> int:
    diff = 0
    print(f"{'run':24s} {'cycles before':>14s} {'after':>8s}  counters")
    for name in sorted(set(a) | set(b)):
        ra, rb = a.get(name), b.get(name)
        if ra is None or rb is None:
            print(f"{name:24s} only in {'after' if ra is None else 'before'}")
            diff += 1
            continue
        moved = [k for k in sorted(set(ra) | set(rb)) if k != "cycles" and ra.get(k) != rb.get(k)]
        same = ra["cycles"] == rb["cycles"] and not moved
        diff += not same
        print(f"{name:24s} {ra['cycles']:14d} {rb['cycles']:8d}  "
              + ("identical" if same else "differ: " + ", ".join(
                  f"{k} {ra.get(k)}->{rb.get(k)}" for k in (["cycles"] if ra["cycles"] != rb["cycles"]
                                                            else []) + moved)))
    print(f"{len(set(a) | set(b)) - diff} of {len(set(a) | set(b))} runs identical")
    return 1 if diff else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="write the table here")
    ap.add_argument("--only", help="comma-separated run names")
    ap.add_argument("--compare", nargs=2, type=Path, metavar=("BEFORE", "AFTER"))
    args = ap.parse_args(argv)
    if args.compare:
        try:
            a, b = (json.loads(p.read_text()) for p in args.compare)
        except (OSError, ValueError) as e:
            print(f"error: --compare: {e}", file=sys.stderr)
            return 2
        return compare(a, b)
    only = args.only.split(",") if args.only else None
    if only:
        unknown = sorted(set(only) - set(runs()))
        if unknown:
            print(f"error: --only: no run {', '.join(unknown)} (runs: {', '.join(runs())})",
                  file=sys.stderr)
            return 2
    table = measure(only)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(table, indent=1, sort_keys=True))
        print(f"wrote {args.json}")
    return 1 if any(r["mismatches"] for r in table.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
