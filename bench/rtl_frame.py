# SPDX-License-Identifier: MIT
"""RTL performance: 1280x720 frames of the procedural forest and car scenes through
the whole T&I unit under Verilator (issue 4's benchmark): primary rays, and with
--kinds primary,shadow the shadow rays of the scene's lights as well.

Prints per scene: MRPS at 500 MHz, the TRV / IST / DRAM bounds of the run and the
utilisation of the tightest, L1 hit rates, DRAM bytes per ray, simulated cycles
per wall second, and the mismatches against the golden model; writes
sim_build/bench/rtl_frame.json.  Targets: >= 54 MRPS and >= 80% utilisation
(default configuration), a 174K-triangle frame in < 10 min of simulation.

    python bench/rtl_frame.py [--scenes forest,car] [--kinds primary] [--res 1280x720] [--trace]
                              [--format 8/23] [--box-format 8/15] [--storage full|packed|quantized]
                              [--box-quant 8] [--tile 8] [build flags: --n-trv 4 --slots 128 ...]

The build flags (--cores, --n-trv, --slots, the L1 sizes, --mem-outst, the stage
counts, --tri-test, --dram, --fronts, ...) are make sim's, with its defaults
(tb/tni/flags.py; `--help` lists them).

--format, --box-format, --tri-test and the stage counts build the unit at another
precision and depth (for example a format at the least depths make precision finds
for it); rays and scene are rounded into the formats as make sim does.  --storage
packed lays nodes and triangles out at their formats' widths (docs/layout.md);
--storage quantized --box-quant k stores the two-BVH's child boxes as k-bit counts
(packed triangles beside them).
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from model.cli import UsageError, add_bvh_arg, add_format_args, add_storage_args, parse_formats, parse_res, parse_storage  # noqa: E402
from model.report import CLOCK_MHZ  # noqa: E402
from model.scene import SceneError  # noqa: E402
from tb.tni import dram  # noqa: E402
from tb.tni.flags import add_build_args, build_kwargs  # noqa: E402
from tb.tni.host import ARCH_PARAM, RtlConfig  # noqa: E402
from tb.tni.sweep import frame  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", default="forest,car",
                    help="names in scenes/, scene files, or shared:NAME (a mesh of ../shared/scenes)")
    ap.add_argument("--kinds", default="primary", help="primary and/or shadow (comma list)")
    ap.add_argument("--res", default="1280x720")
    ap.add_argument("--trace", action="store_true", help="also check every step trace")
    ap.add_argument("--sim", default="verilator", choices=["verilator", "icarus"])
    ap.add_argument("--arch", default="two", choices=list(ARCH_PARAM))
    add_build_args(ap)
    ap.add_argument("--tile", type=int, default=8, help="ray order: TxT tiles in Morton order (0: scanline)")
    add_format_args(ap)
    add_storage_args(ap)
    add_bvh_arg(ap)
    ap.add_argument("--out", default=str(ROOT / "sim_build" / "bench" / "rtl_frame.json"))
    a = ap.parse_args()
    res = parse_res(a.res)
    try:
        fmt, box_fmt = parse_formats(a.format, a.box_format)
        cfg = RtlConfig(arch=a.arch, fmt=fmt, box_fmt=box_fmt, storage=a.storage,
                        box_quant=parse_storage(a.storage, a.box_quant), **build_kwargs(a))
        cfg.check()
    except (ValueError, UsageError) as e:
        raise SystemExit(f"rtl_frame: {e}")
    kinds = a.kinds.split(",")
    if not kinds or not set(kinds) <= {"primary", "shadow"}:
        raise SystemExit(f"rtl_frame: --kinds {a.kinds!r}: expected primary and/or shadow")
    rows = []
    for name, kind in ((n, k) for n in a.scenes.split(",") for k in kinds):
        print(f"{name} {a.res} {kind} rays through the RTL ({a.sim}, ARCH={cfg.arch}, "
              f"N_TRV={cfg.n_trv}, FP {cfg.fmt.name}, box FP {cfg.numerics().bfmt.name}, {cfg.tri_test}, "
              f"{cfg.storage} storage{f' k={cfg.box_quant}' if cfg.box_quant else ''}, "
              f"box {cfg.box_stages} / IST "
              f"{cfg.ist_stages} stages, DRAM {dram.describe(dram.preset(cfg.dram), cfg)})", flush=True)
        cfg.sim = a.sim
        try:
            s = frame(name, res, cfg, a.trace, a.tile, kind=kind, build=a.bvh)
        except (ValueError, UsageError, SceneError) as e:   # no lights (no shadow rays), a bad --bvh or scene
            raise SystemExit(f"rtl_frame: {e}")
        rows.append(s)
        b = s["bounds"]
        print(f"  {s['mrps']:.2f} MRPS at {CLOCK_MHZ:g} MHz ({s['cycles']} cycles, {s['rays']} rays), "
              f"mismatches {s['mismatches']} (traces {'checked' if s['trace_checked'] else 'not checked'})")
        print(f"  bounds MRPS: TRV {b['trv_bound_mrps']:.1f}, IST {b['ist_bound_mrps']:.1f}, "
              f"DRAM {b['dram_bound_mrps']:.1f}; utilisation {100 * s['utilisation']:.1f}% of "
              f"{s['tightest_bound_mrps']:.1f}")
        print(f"  BVH: {s['bvh']}; {s['references']} triangle references of {s['triangles']}"
              + (f", {s['zero_area_dropped']} zero-area dropped" if s['zero_area_dropped'] else ""))
        print(f"  per ray {s['passes_per_ray']:.2f} passes, {s['tri_tests_per_ray']:.2f} tri tests, "
              f"{s['dram_bytes_per_ray']:.1f} DRAM bytes; L1 hit node {100 * s['node_l1_hit_rate']:.2f}% "
              f"tri {100 * s['tri_l1_hit_rate']:.2f}%")
        print(f"  DRAM {s['dram_bytes_per_cycle']:.2f} of {s['dram_peak_bytes_per_cycle']:g} B/cycle used"
              + (f", row hits {100 * s['dram_row_hit_rate']:.1f}%" if s["dram_row_hit_rate"] is not None else ""))
        print(f"  simulation {s['sim_wall_s']:.0f} s, {s['cycles_per_wall_s'] / 1e3:.0f}K cycles/s; "
              f"whole run (model beside it) {s['rtl_run_s']:.0f} s", flush=True)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    meta = {"machine": platform.machine(), "cpus": os.cpu_count(), "python": platform.python_version(),
            "config": {"arch": cfg.arch, "n_trv": cfg.n_trv, "n_ist": cfg.n_ist, "slots": cfg.slots,
                       "ist_jobq": cfg.ist_jobq, "ist_lanes": cfg.ist_lanes, "node_l1_ooo": cfg.l1t_ooo,
                       "mem_outst": cfg.mem_outst, "mem_ist_first": cfg.mem_ist_first,
                       "stack_depth": cfg.stack_depth, "l1": f"{cfg.l1t_sets}x{cfg.l1t_ways}x64B",
                       "format": cfg.fmt.name, "box_format": cfg.numerics().bfmt.name, "tri_test": cfg.tri_test,
                       "storage": cfg.storage, "box_quant": cfg.box_quant,
                       "box_stages": cfg.box_stages,
                       "ist_stages": cfg.ist_stages,
                       "dram": dram.describe(dram.preset(cfg.dram), cfg), "fronts": cfg.fronts}}
    for r in rows:
        r.pop("first_mismatches", None)
    out.write_text(json.dumps({"meta": meta, "scenes": rows}, indent=2, default=float) + "\n")
    print(f"wrote {out}")
    return 1 if any(r["mismatches"] for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
