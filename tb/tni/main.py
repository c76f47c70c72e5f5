# SPDX-License-Identifier: MIT
"""`make sim`: render a scene through the RTL (Verilator by default).

    python -m tb.tni.main --scene scenes/default.toml [--res WxH] [--out DIR] ...

Builds the BVH with the golden model, generates exactly the rays the scene calls
for (primary; shadow rays only with lights; reflection rays only for reflective
materials), simulates each batch through tb/hdl/tb_tni.v in the order of
tb/tni/policy.py, scores every hit and every traversal step against the model
as the simulator runs (in bounded memory), shades the RTL's hits into the image
and writes report.json (DESIGN section 7) and hits.npz.  Exit status 1 on any
mismatch, 2 on bad input (one error line, before any ray is traced).
"""
from __future__ import annotations

import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

from model import bvh, render, report
from model.cli import (BVH_CACHE, DEFAULT_SCENE, Parser, UsageError, add_bvh_arg, add_format_args, add_storage_args,
                       apply_bvh, parse_formats, parse_res, parse_storage)
from model.layout import TRIANGLE
from model.scene import SceneError, load_scene
from tb.tni import dram, policy
from tb.tni.flags import add_build_args, build_kwargs
from tb.tni.host import MEM_WORDS_LOG2_MAX, BenchLimitError, RtlConfig


PASS_COUNTERS = ("trv_passes", "lchd_passes", "rchd_passes", "post_passes")
# what the host holds per ray of a frame (rays, orders, hits of model and RTL,
# shading): measured about 0.6 KB; a frame that would not fit is refused up front
HOST_BYTES_PER_RAY = 1024
TRI_LIMIT = (1 << MEM_WORDS_LOG2_MAX) // TRIANGLE.words
TRI_LIMIT_REASON = "the RTL's 4 GiB address space holds (64-byte records)"


def rtl_section(runs: dict, cfg: RtlConfig, clock_mhz: float) -> dict:
    """Per-kind and total RTL figures: cycles, MRPS, counters, L1, DRAM, bounds."""
    def block(rs):
        rays = sum(r.rays for r in rs)
        cycles = sum(r.cycles for r in rs)
        c = {}
        for r in rs:
            for k, v in r.counters.items():
                c[k] = c.get(k, 0) + v
        dram_b = sum(r.dram_bytes for r in rs)
        rows = {k: sum(r.dram.get(k, 0) for r in rs) for k in dram.ROWS}
        l2 = {k: sum(r.l2.get(k, 0) for r in rs) for k in ("hits", "misses")}
        sim_s = sum(r.sim_s for r in rs)
        mrps = rays / (cycles / clock_mhz) if cycles else 0.0
        per = max(rays, 1)

        def rate(h, m):
            return c[h] / (c[h] + c[m]) if c.get(h, 0) + c.get(m, 0) else None
        # every pass through the TRV pipeline (single pipeline: all four states)
        passes = sum(c.get(k, 0) for k in PASS_COUNTERS) / per
        tests = c.get("tri_tests", 0) / per
        dram_pr = dram_b / per
        peak = dram.peak_bytes_per_cycle(cfg, clock_mhz)
        units = max(1, cfg.cores)           # a system's cores each bring their TRVs and ISTs
        b = {"trv_bound_mrps": units * cfg.n_trv * clock_mhz / passes if passes else None,
             "ist_bound_mrps": units * cfg.n_ist * clock_mhz / tests if tests else None,
             "dram_bound_mrps": peak * clock_mhz / dram_pr if dram_pr else None}
        tight = min(v for v in b.values() if v) if any(b.values()) else None
        return {
            "rays": rays, "cycles": cycles, "mrps": mrps,
            "mismatches": sum(r.mismatches for r in rs),
            "hit_mismatches": sum(r.hit_mismatches for r in rs),
            "trace_mismatches": sum(r.trace_mismatches for r in rs),
            "trace_checked": all(r.trace_checked for r in rs),
            "trace_records": sum(r.trace_records for r in rs),
            "counters": c,
            "node_l1_hit_rate": rate("node_l1_hits", "node_l1_misses"),
            "tri_l1_hit_rate": rate("tri_l1_hits", "tri_l1_misses"),
            "dram_bytes": dram_b, "dram_bytes_per_ray": dram_pr,
            "dram_bytes_per_cycle": dram_b / cycles if cycles else None, "dram_peak_bytes_per_cycle": peak,
            "dram_row_hit_rate": rows["row_hits"] / sum(rows.values()) if sum(rows.values()) else None,
            "dram_rows": rows,
            "l2_hit_rate": l2["hits"] / (l2["hits"] + l2["misses"]) if l2["hits"] + l2["misses"] else None,
            "passes_per_ray": passes, "tri_tests_per_ray": tests,
            "bounds": b, "tightest_bound_mrps": tight,
            "tightest_bound": min((k for k in b if b[k]), key=lambda k: b[k])[:-11] if tight else None,
            "utilisation": mrps / tight if tight else None,
            "sim_wall_s": sim_s, "cycles_per_wall_s": cycles / sim_s if sim_s else None,
            "first_mismatches": [m for r in rs for m in r.first_mismatches][:20],
        }
    out = {"per_kind": {k: block(rs) for k, rs in runs.items()}}
    out["total"] = block([r for rs in runs.values() for r in rs])
    return out


class TreeMemory:
    """Samples, once a second, the proportional set size (PSS: shared pages split
    between the processes sharing them) of this process and all its descendants
    (the simulator, the model's forked worker), and keeps the peak: the memory the
    run really takes, where the RSS of a forked child counts the pages it shares
    with its parent again."""

    def __init__(self, period_s: float = 1.0):
        import threading
        self.peak_mb = 0.0
        self._stop = threading.Event()
        self._t = threading.Thread(target=self._run, args=(period_s,), daemon=True)
        self._t.start()

    @staticmethod
    def tree_pss_mb() -> float:
        parent = {}
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                try:
                    parent[int(d.name)] = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
                except (OSError, ValueError, IndexError):
                    pass
        tree, todo = set(), [os.getpid()]
        while todo:
            p = todo.pop()
            tree.add(p)
            todo += [c for c, pp in parent.items() if pp == p and c not in tree]
        kb = 0
        for p in tree:
            try:
                for line in Path(f"/proc/{p}/smaps_rollup").read_text().splitlines():
                    if line.startswith("Pss:"):
                        kb += int(line.split()[1])
            except (OSError, ValueError):
                pass
        return kb / 1024

    def _run(self, period_s):
        while not self._stop.wait(period_s):
            self.peak_mb = max(self.peak_mb, self.tree_pss_mb())

    def stop(self) -> float:
        self._stop.set()
        self._t.join()
        return self.peak_mb


def resources(runs: dict, out: Path, tree_pss_mb: float | None = None) -> dict:
    """Peak memory of this process and of the largest child (the simulator, the
    model's worker), and the disk the run's files take."""
    me = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    files = {p: b for rs in runs.values() for r in rs for p, b in r.files.items()}
    bench = sum(files.values())          # none is deleted during the run: the peak
    outs = sum(p.stat().st_size for p in out.iterdir() if p.is_file())
    return {"peak_rss_mb": {"host": round(me, 1), "largest_child": round(kids, 1),
                            "sum": round(me + kids, 1)},
            "peak_tree_pss_mb": None if tree_pss_mb is None else round(tree_pss_mb, 1),
            "disk_mb": {"bench_files": round(bench / 2**20, 1), "outputs": round(outs / 2**20, 1)},
            "disk_note": "bench files: the memory image, rays and hits of every run (step traces "
                         "stream through a pipe and are never written)",
            "max_open_model_chunks": max((r.max_open_chunks for rs in runs.values() for r in rs),
                                         default=0)}


def main(argv=None) -> int:
    ap = Parser(prog="python -m tb.tni.main", description="render a scene through the RTL T&I unit")
    ap.add_argument("--scene", default=str(DEFAULT_SCENE))
    ap.add_argument("--res", default=None, help="WIDTHxHEIGHT (default: the scene's)")
    ap.add_argument("--out", default="sim_build/sim")
    ap.add_argument("--arch", default="two", help="two (two-AABB TRV), single (the lean baseline) or paper (the paper-style baseline)")
    add_format_args(ap)
    add_storage_args(ap)
    add_bvh_arg(ap)
    add_build_args(ap)
    ap.add_argument("--sim", default=os.environ.get("SIM", "verilator"),
                    choices=["verilator", "icarus"])
    ap.add_argument("--no-trace", action="store_true",
                    help="check hits only, not the step traces")
    ap.add_argument("--only", default=None, help="comma list of ray kinds to simulate (default: all)")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    try:
        return run(args)
    except (SceneError, UsageError, BenchLimitError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


def _host_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError):
        return 0


def run(args) -> int:
    t0 = time.time()
    w, h = parse_res(args.res)
    try:
        fmt, box_fmt = parse_formats(args.format, args.box_format)
        cfg = RtlConfig(arch=args.arch, fmt=fmt, box_fmt=box_fmt, storage=args.storage,
                        box_quant=parse_storage(args.storage, args.box_quant), sim=args.sim,
                        **build_kwargs(args))
        cfg.check()
    except ValueError as e:
        raise UsageError(str(e)) from None
    only = set(args.only.split(",")) if args.only else None
    if only and not only <= {"primary", "shadow", "reflection"}:
        raise UsageError(f"--only {args.only}: kinds are primary, shadow, reflection")
    # every size limit before any work: triangles (from the scene file, nothing
    # generated yet), the host's memory for the frame's rays, then the memory image
    spec = apply_bvh(load_scene(args.scene, w, h, max_triangles=TRI_LIMIT, limit_reason=TRI_LIMIT_REASON),
                     args.bvh)
    need = policy.max_batch(spec) * 2 * HOST_BYTES_PER_RAY
    if _host_memory() and need > _host_memory():
        raise BenchLimitError(f"{spec.name} at {spec.width}x{spec.height}: its rays need about "
                              f"{need / 2**30:.0f} GB of host memory, this machine has "
                              f"{_host_memory() / 2**30:.0f} GB")
    try:
        scene = bvh.scene_for(spec.tris, cfg.numerics(), spec.bvh, storage=cfg.storage, cache=BVH_CACHE)
    except ValueError as e:
        raise UsageError(f"{spec.name}: {e}") from None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    policy.check_nodes(spec, scene)
    img = bvh.memory_image(scene)
    cfg = policy.frame_sizes(cfg, spec, scene, img)
    t1 = time.time()
    work = out / "rtl"
    mem = TreeMemory()
    tracer = policy.FrameTracer(spec, scene, cfg, work, image=img, trace=not args.no_trace,
                                only=only, workers=args.workers)
    frame = render.render(spec, fmt, tracer, cfg.box_fmt)
    t2 = time.time()
    render.write_png(out / "image.png", frame.image)
    pr = frame.primary                 # the RTL's hits (the model's for --only without primary)
    np.savez_compressed(out / "hits.npz", origin=frame.primary_rays.org,
                        direction=frame.primary_rays.dir, prim_id=pr.prim, t=pr.t, u=pr.u, v=pr.v)
    ucfg = report.UnitConfig(n_trv=cfg.n_trv, n_ist=cfg.n_ist)
    rep = report.build_report(
        scene=spec.name, arch=args.arch, resolution=f"{spec.width}x{spec.height}", frame=frame,
        cfg=ucfg, backend=f"rtl-{cfg.sim}",
        params={"format": fmt.name, "box_format": cfg.numerics().bfmt.name, "stack_depth": cfg.stack_depth, "slots": cfg.slots,
                "box_stages": cfg.box_stages, "ist_stages": cfg.ist_stages,
                "box_rounding": cfg.box_rounding, "tri_test": cfg.tri_test,
                "l1_node": f"{cfg.l1t_sets}x{cfg.l1t_ways}x64B", "l1_tri": f"{cfg.l1i_sets}x{cfg.l1i_ways}x64B",
                "dram_latency": cfg.dram_lat, "dram_bytes_per_cycle": cfg.dram_bytes_per_cycle,
                "dram_jitter": cfg.dram_jit, "dram": dram.describe(dram.preset(cfg.dram), cfg),
                "cores": cfg.cores, "fronts": cfg.fronts,
                "l2": f"{cfg.l2_banks}x{cfg.l2_sets}x{cfg.l2_ways}x64B" if cfg.cores else None,
                "stall_pct": args.stall,
                "leaf_size": spec.leaf_size, "bvh": spec.bvh.describe(), "triangles": int(len(spec.tris)),
                "references": int(len(scene.tris)), "zero_area_dropped": scene.dropped,
                "two_bvh_nodes": scene.two.n, "classic_nodes": scene.classic.n,
                "storage": cfg.storage, "box_quant": cfg.box_quant,
                "scene_bytes": bvh.scene_bytes(scene, cfg.arch),
                "memory_image_bytes": 4 * len(img.words),
                "bench_mem_words": 1 << cfg.mem_words_log2, "bench_max_rays": 1 << cfg.max_rays_log2,
                "rtl_kinds": sorted(tracer.runs)},
        wall_s={"load_build": t1 - t0, "trace_and_sim": t2 - t1, "total": time.time() - t0})
    rep = rtl_report(rep, tracer.runs, cfg, ucfg.clock_mhz)
    rep["resources"] = resources(tracer.runs, out, mem.stop())
    report.write_report(out / "report.json", rep)
    print(summary(rep))
    print(f"wrote {out / 'report.json'}, {out / 'image.png'}, {out / 'hits.npz'}")
    if rep["mismatches"]:
        print(f"FAIL: {rep['mismatches']} rays differ from the golden model", file=sys.stderr)
        return 1
    return 0


MODEL_KEYS = ("counters", "passes_by_state", "bounds", "tightest_bound_mrps", "per_kind")
RTL_KEYS = ("cycles", "mrps", "mismatches", "hit_mismatches", "trace_mismatches", "trace_checked",
            "trace_records", "counters", "node_l1_hit_rate", "tri_l1_hit_rate", "dram_bytes",
            "dram_bytes_per_ray", "dram_bytes_per_cycle", "dram_peak_bytes_per_cycle", "dram_row_hit_rate",
            "dram_rows", "l2_hit_rate", "passes_per_ray", "tri_tests_per_ray", "bounds",
            "tightest_bound_mrps", "tightest_bound", "utilisation", "sim_wall_s",
            "cycles_per_wall_s", "first_mismatches")


def rtl_report(rep: dict, runs: dict, cfg: RtlConfig, clock_mhz: float) -> dict:
    """One meaning per field: the top level and per_kind hold the RTL's figures (of
    the kinds simulated); the golden model's counters and bounds sit under
    "model" (its DRAM bound assumes every fetch goes to DRAM)."""
    rep["model"] = {k: rep.pop(k) for k in MODEL_KEYS}
    rtl = rtl_section(runs, cfg, clock_mhz)
    for k in RTL_KEYS:
        rep[k] = rtl["total"][k]
    rep["rays_simulated"] = rtl["total"]["rays"]
    rep["per_kind"] = rtl["per_kind"]
    return rep


def summary(rep: dict) -> str:
    rays = ", ".join(f"{k} {v}" for k, v in rep["rays"].items())
    m = rep["model"]["bounds"]

    def bounds(b):
        return ", ".join(f"{k[:-11]} {v:.1f}" for k, v in b.items() if k.endswith("_bound_mrps") and v)
    lines = [
        f"scene {rep['scene']}  arch {rep['arch']}  {rep['resolution']}  backend {rep['backend']}",
        f"rays: {rays}  (primary hit rate {100 * rep['primary_hit_rate']:.1f}%)",
        f"model, per ray: {m['passes_per_ray']:.2f} TRV passes (all states), "
        f"{m['tri_tests_per_ray']:.2f} triangle tests, {m['fetch_bytes_per_ray']:.0f} bytes "
        f"fetched (uncached); bounds (MRPS): {bounds(m)}",
        f"RTL: cycles {rep['cycles']}  MRPS {rep['mrps']:.2f} at {rep['clock_mhz']:g} MHz  "
        f"mismatches {rep['mismatches']} ({'hits and steps' if rep['trace_checked'] else 'hits'} "
        f"checked)",
        f"RTL bounds (MRPS): {bounds(rep['bounds'])}; utilisation "
        f"{100 * (rep['utilisation'] or 0):.1f}% of {rep['tightest_bound'] or '-'}",
        f"DRAM {rep['config']['dram']}: {rep['dram_bytes_per_cycle'] or 0:.2f} of "
        f"{rep['dram_peak_bytes_per_cycle']:g} B/cycle used"
        + (f", row hits {100 * rep['dram_row_hit_rate']:.1f}%" if rep["dram_row_hit_rate"] is not None else "")
        + (f"; L2 hits {100 * rep['l2_hit_rate']:.1f}%" if rep["l2_hit_rate"] is not None else ""),
    ]
    for kind, b in rep["per_kind"].items():
        nl, tl = b["node_l1_hit_rate"], b["tri_l1_hit_rate"]
        lines.append(
            f"  {kind:>10}: {b['rays']} rays, {b['cycles']} cycles, {b['mrps']:.2f} MRPS, "
            f"L1 node {100 * (nl or 0):.1f}% tri {100 * (tl or 0):.1f}%, "
            f"{b['dram_bytes_per_ray']:.0f} DRAM B/ray, utilisation "
            f"{100 * (b['utilisation'] or 0):.0f}% of {b['tightest_bound_mrps'] or 0:.1f} MRPS, "
            f"{(b['cycles_per_wall_s'] or 0) / 1e3:.0f}K cycles/s")
    r = rep.get("resources")
    if r:
        pss = r.get("peak_tree_pss_mb")
        lines.append(f"peak memory {pss / 1024 if pss else 0:.2f} GB (PSS of the process tree; RSS "
                     f"{r['peak_rss_mb']['host'] / 1024:.2f} GB host, "
                     f"{r['peak_rss_mb']['largest_child'] / 1024:.2f} GB largest child); "
                     f"disk {r['disk_mb']['bench_files']:.0f} MB bench files")
    lines.append("wall: " + ", ".join(f"{k} {v:.1f}s" for k, v in rep["wall_s"].items()))
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
