# SPDX-License-Identifier: MIT
"""Static timing of every pipelined unit and of the cores it is built of.

    python synth/timing.py [--lib nangate45|sky130hd] [--clock-mhz 500,...]
                           [--formats 8/23] [--units a,b] [--stages 1,2,3]

For every clock target and unit: map onto the library for that target
(synth/synth.py) and time the netlist with OpenSTA (synth/sta.py, which states
the assumptions); report the worst register-to-register, input-to-register,
register-to-output and input-to-output paths with their start and end points,
the worst slack and the Fmax.  The combinational cores (adder, multiplier,
reciprocal, compare, the box and triangle tests) are timed on their own: their
delay says where a pipeline needs registers.  The library's FO4 inverter delay
is measured on the same library, and every path is also given in FO4.

The whole units (the TRVs and the T&I unit of both architectures) are timed
with their register arrays as macros whose delays the flow measures on the
same library (synth/rfmodel.py).

A run whose inputs (the unit's RTL, the flow, the library, the target) are
unchanged since it was last made is taken from sim_build/synth/runs
(synth.synth_cached; --fresh runs everything again), so the report of a long
sweep can be assembled from runs made one unit at a time.

Writes sim_build/timing/report.json and report.md and prints a summary.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import functools
import json
import multiprocessing
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "synth"))
import libs  # noqa: E402
import rfmodel  # noqa: E402
import sta  # noqa: E402
import synth  # noqa: E402

OUT = ROOT / "sim_build" / "timing"
# the pipelined units at their default stage counts, as tni_top instantiates them
UNITS = ["tni_fp_add", "tni_fp_mul", "tni_fp_rcp", "tni_fp_minmax", "tni_ray_aabb2", "tni_ray_aabb1",
         "tni_ist_dp_mt", "tni_ist_dp_wt"]
WHOLE = ["tni_l1_node", "tni_l1_tri", "tni_ist_mt", "tni_ist_wt", "tni_trv_two", "tni_trv_single",
         "tni_trv_paper", "tni_top_two", "tni_top_single", "tni_top_paper"]
CORES = list(synth.CORES)


def where(p: dict | None) -> str:
    return f"{p['start']} -> {p['end']}" if p else "-"


def summary_md(rep: dict) -> str:
    fo4 = rep["fo4_ns"]
    lines = [f"# Static timing: {rep['lib']} ({rep['corner']})", "",
             f"RTL and flow: {rep.get('source', '-')}. FO4 = {fo4 * 1e3:.1f} ps (X1 inverter "
             f"driving four, pin loads only). {rep['sta_assumptions']}", ""]
    for mhz in rep["clock_mhz"]:
        rows = [r for r in rep["rows"] if r["clock_mhz"] == mhz]
        lines += [f"## {mhz:g} MHz ({1e3 / mhz:.3f} ns, {1e3 / mhz / fo4:.0f} FO4)", "",
                  "| unit | format | stages | worst slack ns | critical path ns | FO4 | Fmax MHz "
                  "| meets | worst path (group: start -> end) | FFs | area um2 |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rows:
            t = r["timing"]
            g, worst = sta.worst_group(t)
            lines.append(
                f"| {r['unit']} | {r['format']} | {r['stages'] if r['stages'] is not None else '-'} | "
                f"{t['worst_slack_ns']:+.3f} | {t['min_period_ns']:.3f} | "
                f"{t['min_period_ns'] / fo4:.0f} | {t['fmax_mhz']:.0f} | "
                f"{'yes' if t['worst_slack_ns'] >= 0 else '**no**'} | {g}: {where(worst)} | "
                f"{r['flip_flops']} | {r['area_um2']:.0f} |")
        lines.append("")
    return "\n".join(lines)


def source_state() -> str:
    """The commit the RTL and flow were read from, and whether rtl/ or synth/ differ
    from it: every run of a report is keyed by those files' contents, so this names
    what the whole report was measured on."""
    try:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "rtl", "synth"],
                               capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "not a git checkout"
    return f"commit {rev}" + (" with uncommitted changes in rtl/ or synth/" if dirty else "")


def parse_timed(ap: argparse.ArgumentParser):
    """The flow's arguments added to ``ap`` (and --jobs) and parsed; the flow set
    from them, the library and OpenSTA checked: (arguments, the library's Lib)."""
    synth.add_flow_args(ap)
    ap.add_argument("--jobs", type=int, default=1,
                    help="runs side by side (each yosys and OpenSTA run uses one core)")
    a = ap.parse_args()
    if a.jobs < 1:
        raise SystemExit(f"{ap.prog}: --jobs {a.jobs} is not a positive count")
    synth.set_flow(a)
    lib = libs.get(a.lib)
    libs.liberty(a.lib)
    sta.sta_bin()
    return a, lib


def parallel(fn, items: list, jobs: int):
    """fn(item) for every item, ``jobs`` of them side by side in worker processes
    (forked: they inherit the flow's settings); yields (index, result) as each
    finishes.  With one job, in this process, in order."""
    if jobs == 1:
        for i, it in enumerate(items):
            yield i, fn(it)
        return
    ctx = multiprocessing.get_context("fork")
    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=ctx) as ex:
        futs = {ex.submit(fn, it): i for i, it in enumerate(items)}
        for f in concurrent.futures.as_completed(futs):
            yield futs[f], f.result()


# the longest runs first, so that side-by-side jobs end together: the T&I unit,
# then the other whole units, then the rest (minutes)
def cost_rank(unit: str) -> int:
    return 0 if unit.startswith("tni_top") else 1 if unit.startswith("tni_trv") else \
        2 if unit in synth.WHOLE or unit.startswith("tni_ist") or "_tri_" in unit else 3


def timed_run(job, lib_name: str, fresh: bool) -> dict:
    u, fs, st, mhz = job
    fmt = tuple(int(v) for v in fs.split("/"))
    return synth.synth_cached(u, fmt, st, u not in synth.WHOLE, lib_name, mhz, True, fresh=fresh)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--lib", default=libs.DEFAULT, help=f"one of {', '.join(libs.LIBS)}")
    ap.add_argument("--clock-mhz", default=f"{synth.CLOCK_MHZ:g}", help="comma list of clock targets")
    ap.add_argument("--formats", default="8/23")
    ap.add_argument("--units", default=",".join(UNITS + CORES + WHOLE))
    ap.add_argument("--stages", default="",
                    help="time the pipelined units at these stage counts (comma list) "
                         "instead of their defaults")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--fresh", action="store_true",
                    help="map and time every unit again, also where a run with the same inputs is kept")
    a, lib = parse_timed(ap)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    fo4 = sta.fo4_ns(a.lib, out)
    clocks = [float(c) for c in a.clock_mhz.split(",") if c]
    units = [u for u in a.units.split(",") if u]
    for u in units:
        if u not in synth.UNITS:
            raise SystemExit(f"timing: unknown unit {u!r} (known: {', '.join(UNITS + CORES + WHOLE)})")
    stages = [int(s) for s in a.stages.split(",") if s] or [None]
    jobs = [(u, f, st, mhz) for mhz in clocks for st in stages for u in units for f in a.formats.split(",")
            if st is None or (u not in synth.CORES and u not in synth.WHOLE)]
    print(f"{a.lib}: {lib.corner}; FO4 {fo4 * 1e3:.1f} ps; {len(jobs)} runs, {a.jobs} side by side")
    print(f"{'':>7} {'unit':<15} {'format':>6} {'stages':>6} {'MHz':>5} {'slack ns':>9} {'path ns':>8} "
          f"{'FO4':>5} {'Fmax':>6}  worst path")
    rows: list = [None] * len(jobs)
    t0 = time.time()
    order = sorted(range(len(jobs)), key=lambda i: (cost_rank(jobs[i][0]), i))
    done = 0
    for k, r in parallel(functools.partial(timed_run, lib_name=a.lib, fresh=a.fresh),
                         [jobs[i] for i in order], a.jobs):
        rows[order[k]] = r
        done += 1
        t = r["timing"]
        g, worst = sta.worst_group(t)
        print(f"{done:>3}/{len(jobs):<3} {r['unit']:<15} {r['format']:>6} {str(r['stages'] or '-'):>6} "
              f"{r['clock_mhz']:>5.0f} {t['worst_slack_ns']:>+9.3f} {t['min_period_ns']:>8.3f} "
              f"{t['min_period_ns'] / fo4:>5.0f} {t['fmax_mhz']:>6.0f}  {g}: {where(worst)}"
              + (f" (kept from {r.get('measured', 'an earlier run')})" if r["reused"]
                 else f" ({r['seconds']:.0f} s; {time.time() - t0:.0f} s so far)"),
              flush=True)
    rep = {"lib": a.lib, "corner": lib.corner, "source": source_state(), "fo4_ns": fo4, "clock_mhz": clocks,
           "abc_script": synth.ABC_SCRIPT, "abc_margin": synth.ABC_MARGIN,
           "adders": synth.ADDERS,
           "sta_assumptions": sta.ASSUMPTIONS,
           "register_files": rfmodel.__doc__.split("\n\n")[-1].strip(),
           "seconds": round(time.time() - t0, 1), "rows": rows}
    (out / "report.json").write_text(json.dumps(rep, indent=2) + "\n")
    (out / "report.md").write_text(summary_md(rep) + "\n")
    failing = [r for r in rows if r["timing"]["worst_slack_ns"] < 0 and r["unit"] not in synth.CORES]
    print(f"wrote {out / 'report.json'}, {out / 'report.md'}; "
          f"{len(failing)} of {sum(r['unit'] not in synth.CORES for r in rows)} unit runs miss their clock")


if __name__ == "__main__":
    libs.run(main)
