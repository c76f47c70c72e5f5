# SPDX-License-Identifier: MIT
"""Balance: the T&I unit's MRPS, utilisation and tightest bound around the
default configuration, one factor at a time (issue 14), through the RTL.

For each scene (primary rays in 8x8 Morton tiles, every hit checked against the
golden model) and each configuration: the default (4 TRVs, 1 IST, 128 rays in
flight per TRV, node L1 64 sets x 4 ways, triangle L1 128 sets x 4 ways), then
each factor moved alone: N_TRV, N_IST, SLOTS, the node L1's sets, the triangle
L1's sets.  Prints a line per run as it ends and a table; writes
sim_build/bench/balance.json and balance.md.  Runs --jobs at a time (a build
and a simulation each; every configuration is a Verilator build of its own).

    python bench/balance.py [--scenes car] [--res 320x180] [--jobs 2]
                            [--factors n_trv=2,8;n_ist=2;slots=64,256;l1t_sets=32,128;l1i_sets=64,256]
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from model.cli import parse_res  # noqa: E402
from tb.tni.host import RtlConfig  # noqa: E402

OUT = ROOT / "sim_build" / "bench"
FACTORS = ("n_trv=2,8;n_ist=2;slots=64,256;l1t_sets=32,128;l1i_sets=64,256;ist_jobq=128;ist_lanes=2;"
           "l1t_ooo=1")
NAMES = {"n_trv": "N_TRV", "n_ist": "N_IST", "slots": "SLOTS", "l1t_sets": "node L1 sets",
         "l1i_sets": "triangle L1 sets", "ist_jobq": "IST jobs in flight", "ist_lanes": "IST lanes",
         "l1t_ooo": "node L1 hits pass misses"}


def parse_factors(text: str) -> list[tuple[str, int]]:
    """'a=1,2;b=3' -> [(a, 1), (a, 2), (b, 3)], each a field of RtlConfig."""
    out = []
    for part in (p for p in text.split(";") if p):
        name, _, values = part.partition("=")
        if name not in NAMES:
            raise SystemExit(f"balance: --factors: {name!r} is not one of {', '.join(NAMES)}")
        try:
            out += [(name, int(v)) for v in values.split(",")]
        except ValueError:
            raise SystemExit(f"balance: --factors: {part!r} is not NAME=N,N")
    return out


def one_run(job):
    """One scene at one configuration: rtl_frame's figures."""
    import rtl_frame
    scene, res, cfg, label = job
    t0 = time.time()
    s = rtl_frame.one(scene, res, cfg, False, 8, progress=False)
    return {"scene": scene, "config": label, "mrps": s["mrps"], "utilisation": s["utilisation"],
            "tightest_bound_mrps": s["tightest_bound_mrps"], "tightest_bound": s["tightest_bound"],
            "bounds": s["bounds"], "cycles": s["cycles"],
            "mismatches": s["mismatches"], "tri_l1_hit_rate": s["tri_l1_hit_rate"],
            "node_l1_hit_rate": s["node_l1_hit_rate"], "seconds": round(time.time() - t0)}


def bound_name(r: dict) -> str:
    return (r["tightest_bound"] or "-").upper()      # tb.tni.main.rtl_section's name of it


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="balance")
    ap.add_argument("--scenes", default="car")
    ap.add_argument("--res", default="320x180")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--factors", default=FACTORS, help="NAME=N,N;... (fields: " + ", ".join(NAMES) + ")")
    ap.add_argument("--out", default=str(OUT))
    a = ap.parse_args(argv)
    res = parse_res(a.res)
    if a.jobs < 1:
        raise SystemExit(f"balance: --jobs {a.jobs} is not a positive count")
    base = RtlConfig()
    configs = [("default", base)]
    for name, v in parse_factors(a.factors):
        cfg = dataclasses.replace(base, **{name: v})
        try:
            cfg.check()
        except ValueError as e:
            raise SystemExit(f"balance: --factors: {name}={v}: {e}")
        configs.append((f"{NAMES[name]} {v}", cfg))
    jobs = [(s, res, cfg, label) for s in a.scenes.split(",") for label, cfg in configs]
    print(f"balance: {len(jobs)} runs ({len(configs)} configurations x {len(a.scenes.split(','))} scenes) "
          f"at {a.res}, {a.jobs} at a time", flush=True)
    t0 = time.time()
    rows = []
    with ProcessPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(one_run, j) for j in jobs]
        for f in as_completed(futs):
            r = f.result()
            rows.append(r)
            print(f"  {r['scene']:<7} {r['config']:<22} {r['mrps']:7.2f} MRPS, {100 * r['utilisation']:5.1f}% of "
                  f"{r['tightest_bound_mrps']:.1f} ({bound_name(r)}), mismatches {r['mismatches']} "
                  f"({r['seconds']} s; {time.time() - t0:.0f} s so far)", flush=True)
    order = {lab: i for i, (lab, _) in enumerate(configs)}
    rows.sort(key=lambda r: (r["scene"], order[r["config"]]))
    lines = [f"# Balance around the default configuration ({a.res} primary rays, MRPS at 500 MHz)", "",
             "| scene | configuration | MRPS | vs default | utilisation | tightest bound | TRV / IST / DRAM bound | "
             "L1 hit node / tri | mismatches |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = next(q for q in rows if q["scene"] == r["scene"] and q["config"] == "default")
        b = r["bounds"]
        lines.append(f"| {r['scene']} | {r['config']} | {r['mrps']:.2f} | {r['mrps'] / d['mrps']:.3f} | "
                     f"{100 * r['utilisation']:.1f}% | {bound_name(r)} {r['tightest_bound_mrps']:.1f} | "
                     f"{b['trv_bound_mrps']:.1f} / {b['ist_bound_mrps']:.1f} / {b['dram_bound_mrps']:.1f} | "
                     f"{100 * r['node_l1_hit_rate']:.2f}% / {100 * r['tri_l1_hit_rate']:.2f}% | {r['mismatches']} |")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "balance.json").write_text(json.dumps({"res": a.res, "rows": rows}, indent=2, default=float) + "\n")
    (out / "balance.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'balance.json'}, {out / 'balance.md'} ({time.time() - t0:.0f} s)")
    return 1 if any(r["mismatches"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
