# SPDX-License-Identifier: MIT
"""The benches' DRAM models on their own bench (tb/hdl/tb_dram_bench.v, issue 15):
what the LPDDR3 preset delivers, measured, beside what it states.

* peak bandwidth: sequential lines, as many in flight as the model takes, with
  refresh and without, against the preset's 16 GB/s;
* idle latencies: one request at a time to an empty bank, an open row (hit) and
  another row of the same bank (miss), against the rules' sums;
* streaming against random lines (over 256 MiB), all in flight and one at a
  time: bandwidth, row-hit rate, mean latency;
* the fixed model (16 B/cycle, 50 cycles) beside it.

Every run is also checked request for request against the model's Python
statement (tb/tni/dram.py simulate).  Prints a table; writes
sim_build/bench/dram.json and dram.md.

    python bench/dram.py [--lines 50000] [--sim verilator|icarus]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tb.tni import dram  # noqa: E402

OUT = ROOT / "sim_build" / "bench"


def measure(name: str, addr, wait, mem, work: Path, sim_name: str) -> dict:
    r = dram.run_requests(addr, wait, mem, work, sim_name=sim_name)
    n, ps = len(addr), r["unit_ps"]
    span_ns = (r["response"][-1] - r["accept"][0] + 1) * ps / 1000
    lat = (r["response"] - r["accept"]) * ps / 1000
    row = {"pattern": name, "model": "fixed" if mem is None else mem.name, "requests": n, "unit_ps": ps,
           "gb_per_s": n * dram.LINE_BYTES / span_ns, "latency_ns_mean": float(lat.mean()),
           "latency_ns_max": float(lat.max()), "latency_ns": lat[:4].tolist(),
           **{k: r[k] for k in dram.STATS}}
    rows = r["row_hits"] + r["row_misses"] + r["row_empties"]
    row["row_hit_rate"] = r["row_hits"] / rows if rows else None
    if mem is not None:
        ready = dram.simulate(np.asarray(addr), r["accept"], mem, ps)["ready"]
        want, prev = np.zeros(n, np.int64), -1
        for i, t in enumerate(ready.tolist()):
            prev = want[i] = max(t, prev + 1)
        row["python_model_differs"] = int(np.sum(want != r["response"]))
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="bench/dram.py")
    ap.add_argument("--lines", type=int, default=50000, help="requests of the bandwidth runs")
    ap.add_argument("--sim", default="verilator", choices=["verilator", "icarus"])
    a = ap.parse_args(argv)
    if a.lines < 100:
        raise SystemExit(f"bench/dram.py: --lines {a.lines}: at least 100")
    t0 = time.time()
    mem = dram.PRESETS["lpddr3"]
    n = a.lines
    rng = np.random.default_rng(1)
    seq = np.arange(n) * dram.LINE_BYTES
    rnd = rng.integers(0, (256 << 20) // dram.LINE_BYTES, n) * dram.LINE_BYTES
    bank_row = mem.row_bytes * mem.channels * mem.banks
    idle = np.array([0, 128, bank_row, bank_row + 256])
    few = min(n, 5000)
    runs = [("stream", seq, np.zeros(n), mem), ("stream, no refresh", seq, np.zeros(n), replace(mem, trefi_ns=0.0)),
            ("random", rnd, np.zeros(n), mem),
            ("idle: empty, hit, miss, hit", idle, np.ones(4), mem),
            ("stream, one at a time", seq[:few], np.ones(few), mem),
            ("random, one at a time", rnd[:few], np.ones(few), mem),
            ("stream (fixed)", seq, np.zeros(n), None), ("idle (fixed)", idle, np.ones(4), None)]
    rows = []
    for i, (name, addr, wait, m) in enumerate(runs):
        print(f"  [{i + 1}/{len(runs)}] {name}: {len(addr):,} requests", file=sys.stderr, flush=True)
        rows.append(measure(name, addr, wait, m, OUT / "dram" / f"run{i}", a.sim))
    stated = mem.latencies_ns()
    idle_row = rows[3]
    rep = {"preset": dram.describe(mem, None), "timings_ps": mem.timings_ps(),
           "unit_clock_mhz": 1e6 / rows[0]["unit_ps"],
           "peak_gb_per_s": mem.peak_bytes_per_ns(), "stated_latency_ns": stated, "rows": rows,
           "simulator": a.sim, "seconds": round(time.time() - t0, 1)}
    fixed_peak = 16 * 1000 / rows[0]["unit_ps"]      # RtlConfig's 16 B/cycle, GB/s
    lines = [f"# The DRAM models on their own bench ({a.sim}; the unit's clock {rep['unit_clock_mhz']:g} MHz)", "",
             f"LPDDR3 preset: {rep['preset']} (tb/tni/dram.py: JEDEC JESD209-3 timings, "
             "the controller's own latency 0).", "",
             "Timings as the model uses them (picoseconds, whole DRAM clocks): "
             + ", ".join(f"{k} {v:,}" for k, v in rep["timings_ps"].items()) + ".", "",
             "| pattern | model | requests | GB/s | % of peak | row hits | mean latency ns | max ns "
             "| refresh waits | vs Python model |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        peak = rep["peak_gb_per_s"] if r["model"] != "fixed" else fixed_peak
        hr = "-" if r["row_hit_rate"] is None else f"{100 * r['row_hit_rate']:.1f}%"
        same = "-" if "python_model_differs" not in r else \
            ("same" if r["python_model_differs"] == 0 else f"{r['python_model_differs']} differ")
        lines.append(f"| {r['pattern']} | {r['model']} | {r['requests']:,} | {r['gb_per_s']:.2f} | "
                     f"{100 * r['gb_per_s'] / peak:.1f}% | {hr} | {r['latency_ns_mean']:.1f} | "
                     f"{r['latency_ns_max']:.0f} | {r['refresh_waits']:,} | {same} |")
    lines += ["", f"Idle latencies, stated by the rules (ns): row empty {stated['row_empty']:g}, row hit "
              f"{stated['row_hit']:g}, row miss {stated['row_miss']:g}; measured (ns, whole 2 ns cycles): "
              + ", ".join(f"{v:g}" for v in idle_row["latency_ns"]) + ".",
              f"The fixed model's peak is 16 B/cycle = {fixed_peak:g} GB/s; its idle latency "
              f"{rows[-1]['latency_ns'][0]:g} ns (4 + 50 cycles).", ""]
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "dram.json").write_text(json.dumps(rep, indent=2, default=float) + "\n")
    (OUT / "dram.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"wrote {OUT / 'dram.md'}, {OUT / 'dram.json'} ({time.time() - t0:.0f} s)")
    bad = [r["pattern"] for r in rows if r.get("python_model_differs")]
    if bad:
        print(f"FAIL: the RTL bench's model differs from its Python statement on {', '.join(bad)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
