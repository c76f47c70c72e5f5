# SPDX-License-Identifier: MIT
"""Balance: the T&I unit's MRPS, utilisation and tightest bound around the
default configuration, one factor at a time (issue 14), through the RTL.

For each scene and ray kind (primary rays in 8x8 Morton tiles, or the frame's
shadow rays; every hit checked against the golden model) and each
configuration: the default (4 TRVs, 1 IST, 128 rays in flight per TRV, node L1
64 sets x 4 ways, triangle L1 128 sets x 4 ways), then each factor moved alone:
N_TRV, N_IST, SLOTS, the L1s' sets, the IST's jobs and lanes, the node L1's
order, the memory port's requests in flight and its order (factors joined by +
move together: the port as it was before 2026-12-24 among them), the ray
dealing (RAY_BLOCK 0: the dealing before 2026-12-24; RAY_SPILL_DIV).  Prints a line per run as it ends and a
table; writes
sim_build/bench/balance.json and balance.md.  Runs --jobs at a time (a build
and a simulation each; every configuration is a Verilator build of its own).

    python bench/balance.py [--scenes car] [--kinds primary,shadow] [--res 320x180] [--jobs 2]
                            [--factors n_trv=2,8;n_ist=2;slots=64,256;mem_outst+mem_ist_first=16+1]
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
from model.report import CLOCK_MHZ  # noqa: E402
from tb.tni.host import RtlConfig  # noqa: E402

OUT = ROOT / "sim_build" / "bench"
FACTORS = ("n_trv=2,8;n_ist=2;slots=64,256;l1t_sets=32,128;l1i_sets=64,256;ist_jobq=128;ist_lanes=2;"
           "l1t_ooo=1;mem_outst=16,256;mem_ist_first=0;mem_outst+mem_ist_first=256+0;ray_block=0;ray_spill_div=8")
NAMES = {"n_trv": "N_TRV", "n_ist": "N_IST", "slots": "SLOTS", "l1t_sets": "node L1 sets",
         "l1i_sets": "triangle L1 sets", "ist_jobq": "IST jobs in flight", "ist_lanes": "IST lanes",
         "l1t_ooo": "node L1 hits pass misses", "mem_outst": "memory requests in flight",
         "mem_ist_first": "triangle misses first", "ray_block": "RAY_BLOCK", "ray_spill_div": "RAY_SPILL_DIV"}


def parse_factors(text: str) -> list[dict[str, int]]:
    """'a=1,2;b+c=3+4' -> [{a: 1}, {a: 2}, {b: 3, c: 4}], each key a field of
    RtlConfig (names joined by + move together, their values joined the same way)."""
    out = []
    for part in (p for p in text.split(";") if p):
        names, _, values = part.partition("=")
        names = names.split("+")
        for name in names:
            if name not in NAMES:
                raise SystemExit(f"balance: --factors: {name!r} is not one of {', '.join(NAMES)}")
        try:
            vals = [[int(x) for x in v.split("+")] for v in values.split(",")]
        except ValueError:
            raise SystemExit(f"balance: --factors: {part!r} is not NAME=N,N or NAME+NAME=N+N,N+N")
        if any(len(v) != len(names) for v in vals):
            raise SystemExit(f"balance: --factors: {part!r}: a value for each of {'+'.join(names)}")
        out += [dict(zip(names, v)) for v in vals]
    return out


def one_run(job):
    """One scene's rays of one kind at one configuration: a frame's figures (sweep.frame)."""
    from tb.tni.sweep import frame
    scene, kind, res, cfg, label = job
    t0 = time.time()
    s = frame(scene, res, cfg, False, progress=False, kind=kind, label=f"balance-{kind}")
    return {"scene": scene, "kind": kind, "config": label, "mrps": s["mrps"], "utilisation": s["utilisation"],
            "tightest_bound_mrps": s["tightest_bound_mrps"], "tightest_bound": s["tightest_bound"],
            "bounds": s["bounds"], "cycles": s["cycles"],
            "mismatches": s["mismatches"], "tri_l1_hit_rate": s["tri_l1_hit_rate"],
            "node_l1_hit_rate": s["node_l1_hit_rate"], "seconds": round(time.time() - t0)}


def bound_name(r: dict) -> str:
    return (r["tightest_bound"] or "-").upper()      # tb.tni.main.rtl_section's name of it


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="balance")
    ap.add_argument("--scenes", default="car")
    ap.add_argument("--kinds", default="primary", help="primary and/or shadow (comma list)")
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
    kinds = a.kinds.split(",")
    if not kinds or any(k not in ("primary", "shadow") for k in kinds):
        raise SystemExit(f"balance: --kinds {a.kinds!r}: expected primary and/or shadow")
    for f in parse_factors(a.factors):
        cfg = dataclasses.replace(base, **f)
        said = "+".join(f) + "=" + "+".join(str(v) for v in f.values())
        try:
            cfg.check()
        except ValueError as e:
            raise SystemExit(f"balance: --factors: {said}: {e}")
        configs.append((", ".join(f"{NAMES[n]} {v}" for n, v in f.items()), cfg))
    scenes = a.scenes.split(",")
    jobs = [(s, k, res, cfg, label) for s in scenes for k in kinds for label, cfg in configs]
    print(f"balance: {len(jobs)} runs ({len(configs)} configurations x {len(scenes)} scenes x "
          f"{len(kinds)} kinds) at {a.res}, {a.jobs} at a time", flush=True)
    t0 = time.time()
    rows = []
    with ProcessPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(one_run, j) for j in jobs]
        for f in as_completed(futs):
            r = f.result()
            rows.append(r)
            print(f"  {r['scene']:<7} {r['kind']:<7} {r['config']:<22} {r['mrps']:7.2f} MRPS, {100 * r['utilisation']:5.1f}% of "
                  f"{r['tightest_bound_mrps']:.1f} ({bound_name(r)}), mismatches {r['mismatches']} "
                  f"({r['seconds']} s; {time.time() - t0:.0f} s so far)", flush=True)
    order = {lab: i for i, (lab, _) in enumerate(configs)}
    rows.sort(key=lambda r: (r["scene"], kinds.index(r["kind"]), order[r["config"]]))
    lines = [f"# Balance around the default configuration ({a.res}, MRPS at {CLOCK_MHZ:g} MHz)", "",
             "| scene | rays | configuration | MRPS | vs default | utilisation | tightest bound | "
             "TRV / IST / DRAM bound | L1 hit node / tri | mismatches |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d = next(q for q in rows if q["scene"] == r["scene"] and q["kind"] == r["kind"]
                 and q["config"] == "default")
        b = r["bounds"]
        lines.append(f"| {r['scene']} | {r['kind']} | {r['config']} | {r['mrps']:.2f} | {r['mrps'] / d['mrps']:.3f} | "
                     f"{100 * r['utilisation']:.1f}% | {bound_name(r)} {r['tightest_bound_mrps']:.1f} | "
                     f"{b['trv_bound_mrps']:.1f} / {b['ist_bound_mrps']:.1f} / {b['dram_bound_mrps']:.1f} | "
                     f"{100 * r['node_l1_hit_rate']:.2f}% / {100 * r['tri_l1_hit_rate']:.2f}% | {r['mismatches']} |")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "balance.json").write_text(json.dumps({"res": a.res, "kinds": kinds, "rows": rows}, indent=2, default=float) + "\n")
    (out / "balance.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {out / 'balance.json'}, {out / 'balance.md'} ({time.time() - t0:.0f} s)")
    return 1 if any(r["mismatches"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
