# SPDX-License-Identifier: MIT
"""The paper's Table 1, measured: the two-AABB T&I unit against two readings of
the single-pipeline baseline (paper: as the paper draws it, four sub-pipelines
with buffers and the per-state data in the token; single: the lean one, one
shared pipeline; docs/rtl.md), all in RTL under Verilator, on the forest and car
scenes at 1280x720.

For each scene, ray kind (primary, then the shadow rays of the scene's lights)
and ARCH (two, single, paper), one simulation of the whole T&I unit in its default
configuration (4 TRVs, 1 IST, 128 rays per TRV, 16 KB node L1 per TRV, 32 KB
triangle L1, DRAM 16 B/cycle and 50 cycles), every hit checked against the golden
model.  Prints and writes:
  * MRPS at 500 MHz and the ratio of two-AABB to each baseline;
  * TRV passes per ray by state, triangle tests per ray, L1 hit rates, DRAM bytes
    per ray, simulated cycles per wall second;
  * NAND2-equivalent gates of one TRV and of the whole T&I unit on Nangate45
    (cell area / NAND2_X1, flip-flops included), storage bits separately, their
    Fmax, and the ratio of two-AABB to each baseline (the paper's 0.45 beside);
  * sim_build/bench/table1.json, table1.md and table1.png (bar chart).

    python bench/table1.py [--scenes forest,car] [--kinds primary,shadow]
                           [--archs two,single,paper] [--res 1280x720] [--jobs 2] [--no-synth] [--quick-gates]
                           [--trace] [--synth-only] [--report-only]

Simulations run --jobs at a time (one core each); 25 minutes on 2 cores here (twelve).
Gate counts are those of `make timing`'s runs of the whole units (synth/synth.py
on Nangate45 at 500 MHz, the timing-closed netlists; kept in sim_build/synth/runs
while their inputs are unchanged; when missing, about 40 minutes per T&I unit and
14 per TRV here), or of the area-only quick mapping (--quick-gates, minutes).
--synth-only runs only those, --report-only rebuilds the outputs from the last run.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import platform
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from model import bvh  # noqa: E402
from model.report import CLOCK_MHZ  # noqa: E402
from model.cli import parse_res  # noqa: E402
from model.scene import load_scene  # noqa: E402
from tb.tni import policy  # noqa: E402
from tb.tni.host import RtlConfig  # noqa: E402
from tb.tni.main import rtl_section  # noqa: E402

OUT = ROOT / "sim_build" / "bench"
# the T&I units; a TRV is read from them (trv_of_top)
ARCHS = ["two", "single", "paper"]
BASELINES = ["paper", "single"]       # the baselines' columns, in the table's order
SYNTH_UNITS = [f"tni_top_{a}" for a in ARCHS]
NAMES = {"paper": "paper-style single", "single": "lean single", "two": "two-AABB"}
# the paper's Table 1 (HD primary rays, 500 MHz): single pipeline, two-AABB
PAPER = {"forest": {"single": 18.57, "two": 54.41}, "car": {"single": 18.02, "two": 51.83},
         "gates": {"single": 9.2e6, "two": 4.1e6}}
PAPER_SCENE = {"forest": "Fairy Forest", "car": "Ferrari"}


def run_job(scene_name: str, kind: str, arch: str, res, trace: bool, workers: int) -> dict:
    """One simulation: `kind` rays of the scene through the `arch` build, in the
    order and batches of tb/tni/policy.py (the rays before it: the model's)."""
    spec = load_scene(ROOT / "scenes" / f"{scene_name}.toml", *res)
    t0 = time.time()
    cfg = RtlConfig(arch=arch)
    scene = bvh.build_scene(spec.tris, cfg.fmt, spec.bvh)
    img = bvh.memory_image(scene)
    cfg = policy.frame_sizes(cfg, spec, scene, img)
    tag = hashlib.sha1(cfg.build_id().encode()).hexdigest()[:8]
    work = OUT / f"table1-{scene_name}-{kind}-{tag}"
    runs = policy.run_kind(spec, scene, cfg, work, kind, image=img, trace=trace, workers=workers)
    sec = rtl_section({kind: runs}, cfg, CLOCK_MHZ)["total"]
    sec.pop("first_mismatches", None)
    sec.update({"scene": scene_name, "kind": kind, "arch": arch, "triangles": int(len(spec.tris)),
                "resolution": f"{spec.width}x{spec.height}", "job_s": time.time() - t0,
                "mismatch_examples": [m for r in runs for m in r.first_mismatches][:5]})
    return sec


def synth_rows(skip: bool, quick: bool = False) -> dict | None:
    """Gate counts of the whole units on the default library at the flow's clock:
    the runs of `make timing` (the timing-closed netlists; synth.synth_cached keeps
    them while their inputs are unchanged), or with quick the area-only quick
    mapping.  skip: only runs already kept (None if one is missing)."""
    sys.path.insert(0, str(ROOT / "synth"))
    import libs
    import synth
    lib = libs.DEFAULT
    rows = []
    for u in SYNTH_UNITS:
        args = (u, (8, 23), None, False, lib, synth.CLOCK_MHZ, not quick, None)
        if not (synth.OUT / "runs" / f"{u}-{synth.run_digest(*args)}.json").exists():
            if skip:
                return None
            print(f"synthesising {u} on {lib} ({'quick, area only' if quick else 'timed'}; "
                  f"{'minutes' if quick else 'about 40 minutes for a T&I unit, 14 for a TRV'})",
                  flush=True)
        rows.append(synth.synth_cached(*args[:7]))
    lib_path = libs.liberty(lib)
    return {"lib": lib, "corner": libs.get(lib).corner, "clock_mhz": synth.CLOCK_MHZ, "timed": not quick,
            "nand2_um2": libs.cell_area(lib_path, libs.get(lib).nand2),
            "yosys": subprocess.run([synth.yosys_bin(), "-V"], capture_output=True, text=True).stdout.strip(),
            "rows": rows}


def trv_of_top(top: dict) -> dict:
    """One TRV as it sits in a T&I unit's hierarchical netlist: its module and the
    modules below it, each times its instances (tb/tni/sweep.py inclusive_totals),
    from the run's stat and memory dump."""
    sys.path.insert(0, str(ROOT / "synth"))
    import libs
    import synth
    from tb.tni.sweep import cell_counts, inclusive_totals, own_area
    stem = ROOT / top["netlist"].removesuffix(".netlist.v")
    stat = Path(f"{stem}.stat.txt").read_text()
    lib_path = libs.liberty(top["lib"])

    def own_ffs(body: str) -> float:
        return sum(n for c, n in cell_counts(body) if libs.has_cell(lib_path, c) and libs.is_sequential(lib_path, c))
    area = inclusive_totals(stat, own_area)
    name = next(n for n in area if synth.module_base(n) == "tni_trv")
    a = area[name]
    nand2 = libs.cell_area(lib_path, libs.get(top["lib"]).nand2)
    bits = synth.memory_bits(Path(f"{stem}.mem.txt").read_text(), name.lstrip("\\"))
    lib = libs.get(top["lib"])
    return {"nand2_eq": round(a / nand2, 1), "area_um2": round(a, 1),
            "flip_flops": int(inclusive_totals(stat, own_ffs)[name]),
            "logic_nand2": None, "storage_bits": bits,
            "storage_sram_um2": round(bits * lib.bitcell_um2 * (1 + lib.sram_overhead), 1),
            "min_period_ns": None, "fmax_mhz": None}


def gates_table(rep: dict | None) -> dict | None:
    if rep is None:
        return None
    by = {r["unit"]: r for r in rep["rows"]}
    out = {}
    for arch in ARCHS:
        top = by[f"tni_top_{arch}"]
        # one TRV: its own run, or as it sits in the T&I unit's netlist
        trv = by.get(f"tni_trv_{arch}") or trv_of_top(top)
        out[arch] = {k: {"logic_nand2": r["logic_nand2"], "flip_flops": r["flip_flops"],
                         "logic_ff_nand2": r["nand2_eq"], "area_um2": r["area_um2"],
                         "storage_bits": r["storage_bits"], "storage_sram_um2": r["storage_sram_um2"],
                         "min_period_ns": r.get("min_period_ns"), "fmax_mhz": r.get("fmax_mhz")}
                     for k, r in (("trv", trv), ("tni", top))}
    out["ratio_two_over"] = {
        b: {k: {m: out["two"][k][m] / out[b][k][m] for m in ("logic_ff_nand2", "storage_bits")}
            for k in ("trv", "tni")} for b in BASELINES}
    for k in ("lib", "corner", "clock_mhz", "timed", "nand2_um2", "yosys"):
        out[k] = rep.get(k)
    return out


def markdown(rows: list, gates: dict | None) -> str:
    lines = []
    by = {(r["scene"], r["kind"], r["arch"]): r for r in rows}
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    kinds = list(dict.fromkeys(r["kind"] for r in rows))
    cols = [a for a in BASELINES + ["two"] if any(r["arch"] == a for r in rows)]
    bases = [b for b in BASELINES if b in cols]
    lines.append("| scene | rays | " + " | ".join(f"MRPS {NAMES[a]}" for a in cols) + " | "
                 + " | ".join(f"two / {NAMES[b]}" for b in bases if "two" in cols)
                 + " | paper's single | paper's two-AABB | paper's ratio |")
    lines.append("|---|---|" + "---|" * (len(cols) + len(bases) * ("two" in cols) + 3))
    for s in scenes:
        for k in kinds:
            got = {a: by.get((s, k, a)) for a in cols}
            if not all(got.values()):
                continue
            p = PAPER.get(s) if k == "primary" else None
            pp = (f"{p['single']:.2f} | {p['two']:.2f} | {p['two'] / p['single']:.2f}" if p
                  else "- | - | -")
            ratios = [f"{got['two']['mrps'] / got[b]['mrps']:.2f}" for b in bases if "two" in cols]
            lines.append(f"| {s} ({PAPER_SCENE.get(s, s)} stand-in) | {k} {got[cols[0]]['rays']:,} | "
                         + " | ".join(f"{got[a]['mrps']:.2f}" for a in cols) + " | "
                         + " | ".join(ratios) + f" | {pp} |")
    if gates:
        g = gates
        lines.append("")
        lines.append(f"| NAND2-eq (logic + FFs, {g.get('lib')}) | "
                     + " | ".join(NAMES[a] for a in BASELINES + ["two"]) + " | "
                     + " | ".join(f"two / {NAMES[b]}" for b in BASELINES)
                     + " | paper's single | paper's two-AABB | paper's ratio |")
        lines.append("|---|" + "---|" * (len(ARCHS) + len(BASELINES) + 3))
        for k, name in (("trv", "one TRV"), ("tni", "whole T&I (4 TRV, 1 IST, L1s)")):
            pp = ("9.2M | 4.1M | 0.45" if k == "tni" else "- | - | -")
            lines.append(f"| {name} | " + " | ".join(f"{g[a][k]['logic_ff_nand2']:,.0f}" for a in BASELINES + ["two"])
                         + " | " + " | ".join(f"{g['ratio_two_over'][b][k]['logic_ff_nand2']:.2f}" for b in BASELINES)
                         + f" | {pp} |")
        for k, name in (("trv", "one TRV"), ("tni", "whole T&I")):
            lines.append(f"| {name}: storage bits | " + " | ".join(f"{g[a][k]['storage_bits']:,}" for a in BASELINES + ["two"])
                         + " | " + " | ".join(f"{g['ratio_two_over'][b][k]['storage_bits']:.2f}" for b in BASELINES)
                         + " | - | - | - |")
        if g.get("timed"):
            f = {a: g[a]["tni"]["fmax_mhz"] for a in ARCHS}
            lines.append(f"| whole T&I: Fmax MHz (OpenSTA, {g.get('lib')}) | "
                         + " | ".join(f"{f[a]:.0f}" for a in BASELINES + ["two"]) + " | "
                         + " | ".join("-" for _ in BASELINES) + " | 500 | 500 | - |")
    lines.append("")
    lines.append("| scene | rays | ARCH | passes/ray TRV | LCHD | RCHD | POST | of which backtrack "
                 "| tri tests/ray | node L1 | tri L1 | DRAM B/ray | utilisation | sim cycles/s | "
                 "mismatches |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        c, n = r["counters"], max(r["rays"], 1)
        lines.append(
            f"| {r['scene']} | {r['kind']} | {r['arch']} | {c.get('trv_passes', 0) / n:.2f} | "
            f"{c.get('lchd_passes', 0) / n:.2f} | {c.get('rchd_passes', 0) / n:.2f} | "
            f"{c.get('post_passes', 0) / n:.2f} | {c.get('bt_passes', 0) / n:.2f} | "
            f"{r['tri_tests_per_ray']:.2f} | {100 * (r['node_l1_hit_rate'] or 0):.2f}% | "
            f"{100 * (r['tri_l1_hit_rate'] or 0):.2f}% | {r['dram_bytes_per_ray']:.1f} | "
            f"{100 * (r['utilisation'] or 0):.1f}% | {(r['cycles_per_wall_s'] or 0) / 1e3:.0f}K | "
            f"{r['mismatches']} |")
    return "\n".join(lines) + "\n"


def chart(rows: list, gates: dict | None, path: Path):
    """Grouped bars: MRPS per scene and kind, both ARCHs; gates beside."""
    from PIL import Image, ImageDraw
    groups = [(f"{r['scene']} {r['kind']}", {q["arch"]: q["mrps"] for q in rows
                                             if (q["scene"], q["kind"]) == (r["scene"], r["kind"])})
              for r in rows if r["arch"] == "two"]
    W, H, top, base = 1000, 480, 50, 400
    im = Image.new("RGB", (W, H), "white")
    d = ImageDraw.Draw(im)
    col = {"paper": (150, 80, 160), "single": (200, 90, 60), "two": (50, 110, 190)}
    d.text((20, 12), f"Table 1 measured: MRPS at {CLOCK_MHZ:g} MHz (left), NAND2-eq logic of the T&I unit "
                     "(right); purple paper-style single, red lean single, blue two-AABB", fill="black")
    vmax = max([v for _, g in groups for v in g.values()] + [1.0])
    n = len(groups) + (1 if gates else 0)
    slot = (W - 80) // max(n, 1)
    d.line((60, base, W - 20, base), fill="black")
    for i, (name, g) in enumerate(groups):
        x0 = 70 + i * slot
        for j, arch in enumerate(BASELINES + ["two"]):
            v = g.get(arch, 0.0)
            h = (base - top) * v / vmax
            x = x0 + j * (slot // 4)
            d.rectangle((x, base - h, x + slot // 4 - 6, base), fill=col[arch])
            d.text((x, base - h - 14), f"{v:.1f}", fill="black")
        d.text((x0, base + 8), name, fill="black")
    if gates:
        x0 = 70 + len(groups) * slot
        gm = max(gates[a]["tni"]["logic_ff_nand2"] for a in ARCHS)
        for j, arch in enumerate(BASELINES + ["two"]):
            v = gates[arch]["tni"]["logic_ff_nand2"]
            h = (base - top) * v / gm
            x = x0 + j * (slot // 4)
            d.rectangle((x, base - h, x + slot // 4 - 6, base), fill=col[arch])
            d.text((x, base - h - 14), f"{v / 1e6:.2f}M", fill="black")
        d.text((x0, base + 8), "T&I gates (logic+FF)", fill="black")
    im.save(path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", default="forest,car")
    ap.add_argument("--kinds", default="primary,shadow")
    ap.add_argument("--archs", default=",".join(ARCHS), help="the builds to simulate (comma list)")
    ap.add_argument("--res", default="1280x720")
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                    help="simulations at a time")
    ap.add_argument("--trace", action="store_true", help="also check every step trace (slow)")
    ap.add_argument("--no-synth", action="store_true", help="skip the gate counts unless kept")
    ap.add_argument("--quick-gates", action="store_true",
                    help="gate counts from the area-only quick mapping instead of the timed runs")
    ap.add_argument("--synth-only", action="store_true", help="only the gate counts")
    ap.add_argument("--report-only", action="store_true",
                    help="no simulation: rebuild table, chart and json from the last table1.json "
                         "and the cached gate counts")
    a = ap.parse_args(argv)
    if a.synth_only:
        gates = gates_table(synth_rows(False, a.quick_gates))
        print(json.dumps({k: gates[k] for k in ARCHS}, indent=1))
        return 0
    res = parse_res(a.res)
    for k in a.kinds.split(","):
        if k not in ("primary", "shadow"):
            raise SystemExit(f"table1: --kinds {k!r}: expected primary and/or shadow")
    OUT.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    if a.report_only:
        last = json.loads((OUT / "table1.json").read_text())
        return report(last["rows"], a, last["meta"], t0)
    archs = a.archs.split(",")
    if not archs or not set(archs) <= set(ARCHS):
        raise SystemExit(f"table1: --archs {a.archs!r}: expected some of {', '.join(ARCHS)}")
    jobs = [(s, k, arch) for k in a.kinds.split(",") for s in a.scenes.split(",") for arch in archs]
    # the slowest (single pipeline, big scenes) first, so that the two cores stay busy
    jobs.sort(key=lambda j: (j[2] == "two", j[1] != "primary"))
    workers = max(1, (os.cpu_count() or 1) // a.jobs)
    rows = []
    print(f"table1: {len(jobs)} simulations, {a.jobs} at a time", flush=True)
    with ProcessPoolExecutor(a.jobs) as ex:
        futs = {ex.submit(run_job, s, k, arch, res, a.trace, workers): (s, k, arch)
                for s, k, arch in jobs}
        for f in as_completed(futs):
            r = f.result()
            rows.append(r)
            print(f"  {r['scene']:>6} {r['kind']:>7} {r['arch']:>6}: {r['rays']} rays, "
                  f"{r['mrps']:.2f} MRPS, {r['passes_per_ray']:.1f} passes/ray, "
                  f"L1 node {100 * (r['node_l1_hit_rate'] or 0):.2f}%, "
                  f"{r['dram_bytes_per_ray']:.1f} DRAM B/ray, mismatches {r['mismatches']}, "
                  f"{(r['cycles_per_wall_s'] or 0) / 1e3:.0f}K cycles/s, {r['job_s']:.0f} s "
                  f"[{time.time() - t0:.0f} s]", flush=True)
    order = {j: i for i, j in enumerate((s, k, arch) for k in a.kinds.split(",")
                                        for s in a.scenes.split(",") for arch in archs)}
    rows.sort(key=lambda r: order[(r["scene"], r["kind"], r["arch"])])
    meta = {"machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "clock_mhz": CLOCK_MHZ, "resolution": a.res, "trace_checked": a.trace,
            "config": {"n_trv": 4, "n_ist": 1, "slots": 128, "stack_depth": 8, "l1_node": "64x4x64B",
                       "l1_tri": "128x4x64B", "dram_latency": 50, "dram_bytes_per_cycle": 16},
            "sim_wall_s": time.time() - t0}
    return report(rows, a, meta, t0)


def report(rows: list, a, meta: dict, t0: float) -> int:
    gates = gates_table(synth_rows(a.no_synth or a.report_only, a.quick_gates))
    md = markdown(rows, gates)
    print()
    print(md)
    by = {(r["scene"], r["kind"], r["arch"]): r["mrps"] for r in rows}
    ratios = {b: {f"{s}-{k}": by[(s, k, "two")] / by[(s, k, b)]
                  for (s, k, arch) in by if arch == "two" and (s, k, b) in by} for b in BASELINES}
    doc = {"meta": meta, "rows": rows, "mrps_ratio_two_over": ratios, "gates": gates,
           "paper": PAPER}
    (OUT / "table1.json").write_text(json.dumps(doc, indent=2, default=float) + "\n")
    (OUT / "table1.md").write_text(md)
    chart(rows, gates, OUT / "table1.png")
    print(f"wrote {OUT / 'table1.json'}, {OUT / 'table1.md'}, {OUT / 'table1.png'} "
          f"in {time.time() - t0:.0f} s")
    return 1 if any(r["mismatches"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
