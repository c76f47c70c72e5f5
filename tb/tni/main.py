"""`make sim`: render a scene through the RTL (Verilator by default).

    python -m tb.tni.main --scene scenes/default.toml [--res WxH] [--out DIR] ...

Builds the BVH with the golden model, generates exactly the rays the scene calls
for (primary; shadow rays only with lights; reflection rays only for reflective
materials), simulates each batch through tb/hdl/tb_tni.v, scores every hit and
every traversal step against the model, shades the RTL's hits into the image and
writes report.json (DESIGN section 7).  Exit status 1 on any mismatch, 2 on bad
input.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from model import bvh, render, report
from model.cli import DEFAULT_SCENE, UsageError, parse_res
from model.fp import Format
from model.geometry import BOX_DIRECTED, BOX_RNE, MT, WATERTIGHT
from model.scene import SceneError, load_scene
from model.traverse import Result, traverse
from tb.tni.host import RtlConfig, run_rays, shadow_order, tile_order


PASS_COUNTERS = ("trv_passes", "lchd_passes", "rchd_passes", "post_passes")


def rtl_section(runs: dict, cfg: RtlConfig, clock_mhz: float) -> dict:
    """Per-kind and total RTL figures: cycles, MRPS, counters, L1, DRAM, bounds."""
    def block(rs):
        rays = sum(r.rays for r in rs)
        cycles = sum(r.cycles for r in rs)
        c = {}
        for r in rs:
            for k, v in r.counters.items():
                c[k] = c.get(k, 0) + v
        dram = sum(r.dram_bytes for r in rs)
        sim_s = sum(r.sim_s for r in rs)
        mrps = rays / (cycles / clock_mhz) if cycles else 0.0
        per = max(rays, 1)

        def rate(h, m):
            return c[h] / (c[h] + c[m]) if c.get(h, 0) + c.get(m, 0) else None
        # every pass through the TRV pipeline (single pipeline: all four states)
        passes = sum(c.get(k, 0) for k in PASS_COUNTERS) / per
        tests = c.get("tri_tests", 0) / per
        dram_pr = dram / per
        b = {"trv_bound_mrps": cfg.n_trv * clock_mhz / passes if passes else None,
             "ist_bound_mrps": cfg.n_ist * clock_mhz / tests if tests else None,
             "dram_bound_mrps": cfg.dram_bytes_per_cycle * clock_mhz / dram_pr if dram_pr else None}
        tight = min(v for v in b.values() if v) if any(b.values()) else None
        return {
            "rays": rays, "cycles": cycles, "mrps": mrps,
            "mismatches": sum(r.mismatches for r in rs),
            "hit_mismatches": sum(r.hit_mismatches for r in rs),
            "trace_mismatches": sum(r.trace_mismatches for r in rs),
            "trace_checked": all(r.trace_checked for r in rs),
            "counters": c,
            "node_l1_hit_rate": rate("node_l1_hits", "node_l1_misses"),
            "tri_l1_hit_rate": rate("tri_l1_hits", "tri_l1_misses"),
            "dram_bytes": dram, "dram_bytes_per_ray": dram_pr,
            "passes_per_ray": passes, "tri_tests_per_ray": tests,
            "bounds": b, "tightest_bound_mrps": tight,
            "utilisation": mrps / tight if tight else None,
            "sim_wall_s": sim_s, "cycles_per_wall_s": cycles / sim_s if sim_s else None,
            "first_mismatches": [m for r in rs for m in r.first_mismatches][:20],
        }
    out = {"per_kind": {k: block(rs) for k, rs in runs.items()}}
    out["total"] = block([r for rs in runs.values() for r in rs])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tb.tni.main",
                                 description="render a scene through the RTL T&I unit")
    ap.add_argument("--scene", default=str(DEFAULT_SCENE))
    ap.add_argument("--res", default=None, help="WIDTHxHEIGHT (default: the scene's)")
    ap.add_argument("--out", default="sim_build/sim")
    ap.add_argument("--arch", default="two", help="two (two-AABB TRV) or single (the baseline)")
    ap.add_argument("--format", default="8/23", help="EXP_W/MAN_W")
    ap.add_argument("--stack-depth", type=int, default=8)
    ap.add_argument("--n-trv", type=int, default=4)
    ap.add_argument("--n-ist", type=int, default=1)
    ap.add_argument("--slots", type=int, default=128, help="rays in flight per TRV")
    ap.add_argument("--box-rounding", default=BOX_DIRECTED, choices=[BOX_DIRECTED, BOX_RNE])
    ap.add_argument("--tri-test", default=MT, choices=[MT, WATERTIGHT])
    ap.add_argument("--sim", default=os.environ.get("SIM", "verilator"),
                    choices=["verilator", "icarus"])
    ap.add_argument("--dram-latency", type=int, default=50, help="cycles")
    ap.add_argument("--dram-jitter", type=int, default=0, help="extra random latency, cycles")
    ap.add_argument("--stall", type=int, default=0, help="%% random stalls at the ray source and hit sink")
    ap.add_argument("--no-trace", action="store_true",
                    help="check hits only, not the step traces (faster on big frames)")
    ap.add_argument("--only", default=None, help="comma list of ray kinds to simulate (default: all)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    try:
        return run(args)
    except (SceneError, UsageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def run(args) -> int:
    t0 = time.time()
    w, h = parse_res(args.res)
    spec = load_scene(args.scene, w, h)
    try:
        fmt = Format.parse(args.format)
        cfg = RtlConfig(arch=args.arch, fmt=fmt, n_trv=args.n_trv, n_ist=args.n_ist,
                        stack_depth=args.stack_depth, slots=args.slots, tri_test=args.tri_test,
                        box_rounding=args.box_rounding, sim=args.sim, dram_lat=args.dram_latency, dram_jit=args.dram_jitter,
                        src_stall_pct=args.stall, sink_stall_pct=args.stall)
        cfg.check()
    except ValueError as e:
        raise UsageError(str(e)) from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scene = bvh.build_scene(spec.tris, fmt, spec.leaf_size)
    img = bvh.memory_image(scene)
    if cfg.sim == "icarus":
        # Icarus elaborates the bench's memories for many minutes at the Verilator
        # sizes (32 MB DRAM, 1M rays): size them to this scene instead
        cfg.mem_words_log2 = max(12, int(np.ceil(np.log2(len(img.words)))))
        most = spec.width * spec.height * max(1, len(spec.lights))
        cfg.max_rays_log2 = max(6, int(np.ceil(np.log2(most))))
    t1 = time.time()
    num = cfg.numerics()
    runs: dict = {}
    only = set(args.only.split(",")) if args.only else None
    max_rays = 1 << cfg.max_rays_log2

    seen: dict = {}          # the first result of each kind (shadow rays follow primary hits)

    def tracer(rays, kind) -> Result:
        model = traverse(cfg.arch, scene, rays, num, cfg.stack_depth, trace=not args.no_trace,
                         workers=args.workers)
        if only is not None and kind not in only:
            print(f"{kind:>10}: {len(rays)} rays, model only (--only)", file=sys.stderr)
            seen.setdefault(kind, model)
            return model
        print(f"{kind:>10}: {len(rays)} rays through the RTL ({cfg.sim})", file=sys.stderr)
        parts = []
        for lo in range(0, len(rays), max_rays):
            sub = rays.subset(slice(lo, lo + max_rays))
            msub = model if len(rays) <= max_rays else traverse(
                cfg.arch, scene, sub, num, cfg.stack_depth, trace=not args.no_trace,
                workers=args.workers)
            # primary rays leave the ray generator in 8x8 tiles (Morton order),
            # shadow rays hit by hit in that order; reflection rays in the order of
            # the hits that spawned them
            order = None
            whole = len(parts) == 0 and len(rays) <= max_rays
            if kind == "primary" and len(rays) == spec.width * spec.height and whole:
                order = tile_order(spec.width, spec.height, 8)
            elif kind == "shadow" and whole and "primary" in seen and \
                    len(rays) == int(seen["primary"].hit.sum()) * len(spec.lights):
                order = shadow_order(tile_order(spec.width, spec.height, 8), seen["primary"].hit,
                                     len(spec.lights))
            r = run_rays(scene, sub, cfg, out / "rtl", image=img, trace=not args.no_trace,
                         progress=True, model=msub, label=kind, order=order)
            parts.append(r)
            runs.setdefault(kind, []).append(r)
            for m in r.first_mismatches[:5]:
                print(f"  mismatch: {m}", file=sys.stderr)
        res = parts[0].result if len(parts) == 1 else _concat([p.result for p in parts])
        # hits from the RTL; the model's counters feed the model-side bounds
        seen.setdefault(kind, res)
        return Result(res.hit, res.prim, res.t, res.u, res.v, model.counters)

    frame = render.render(spec, fmt, tracer)
    t2 = time.time()
    render.write_png(out / "image.png", frame.image)
    ucfg = report.UnitConfig(n_trv=cfg.n_trv, n_ist=cfg.n_ist)
    rep = report.build_report(
        scene=spec.name, arch=args.arch, resolution=f"{spec.width}x{spec.height}", frame=frame,
        cfg=ucfg, backend=f"rtl-{cfg.sim}",
        params={"format": fmt.name, "stack_depth": cfg.stack_depth, "slots": cfg.slots,
                "box_rounding": cfg.box_rounding, "tri_test": cfg.tri_test,
                "l1_node": f"{cfg.l1t_sets}x{cfg.l1t_ways}x64B", "l1_tri": f"{cfg.l1i_sets}x{cfg.l1i_ways}x64B",
                "dram_latency": cfg.dram_lat, "dram_bytes_per_cycle": cfg.dram_bytes_per_cycle,
                "dram_jitter": cfg.dram_jit, "stall_pct": args.stall,
                "leaf_size": spec.leaf_size, "triangles": int(len(spec.tris)),
                "two_bvh_nodes": scene.two.n, "classic_nodes": scene.classic.n},
        wall_s={"load_build": t1 - t0, "trace_and_sim": t2 - t1, "total": time.time() - t0})
    rtl = rtl_section(runs, cfg, ucfg.clock_mhz)
    tot = rtl["total"]
    rep["rtl"] = rtl
    rep["cycles"] = tot["cycles"]
    rep["mrps"] = tot["mrps"]
    rep["mismatches"] = tot["mismatches"]
    rep["utilisation"] = tot["utilisation"]
    report.write_report(out / "report.json", rep)
    print(report.summary(rep))
    for kind, b in rtl["per_kind"].items():
        nl = b["node_l1_hit_rate"]
        tl = b["tri_l1_hit_rate"]
        print(f"  {kind:>10}: {b['rays']} rays, {b['cycles']} cycles, {b['mrps']:.2f} MRPS, "
              f"L1 node {100 * (nl or 0):.1f}% tri {100 * (tl or 0):.1f}%, "
              f"{b['dram_bytes_per_ray']:.0f} DRAM B/ray, utilisation "
              f"{100 * (b['utilisation'] or 0):.0f}% of {b['tightest_bound_mrps'] or 0:.1f} MRPS, "
              f"{(b['cycles_per_wall_s'] or 0) / 1e3:.0f}K cycles/s")
    print(f"wrote {out / 'report.json'}, {out / 'image.png'}")
    if tot["mismatches"]:
        print(f"FAIL: {tot['mismatches']} rays differ from the golden model", file=sys.stderr)
        return 1
    return 0


def _concat(parts):
    return Result(*(np.concatenate([getattr(p, f) for p in parts]) for f in ("hit", "prim", "t", "u", "v")),
                  {})


if __name__ == "__main__":
    sys.exit(main())
