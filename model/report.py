# SPDX-License-Identifier: MIT
"""The run report (DESIGN section 7): counters, bounds, utilisation, summary."""
from __future__ import annotations

import json
from dataclasses import dataclass

from .traverse import Result

DRAM_BYTES_PER_CYCLE = 16
# the unit's clock (the paper's 500 MHz): every MRPS and bound, the benches' clock
# (tb/common/sim.py PERIOD_NS) and the synthesis flows' default target
CLOCK_MHZ = 500.0


@dataclass
class UnitConfig:
    """The T&I configuration a report is computed for (DESIGN section 6 defaults)."""

    n_trv: int = 4
    n_ist: int = 1
    clock_mhz: float = CLOCK_MHZ
    dram_bytes_per_cycle: int = DRAM_BYTES_PER_CYCLE


def sum_counters(results: list[Result]) -> dict:
    out: dict = {}
    for r in results:
        for k, v in r.counters.items():
            out[k] = out.get(k, 0) + v
    return out


def bounds(c: dict, cfg: UnitConfig, arch: str) -> dict:
    """MRPS bounds from pass counts: each TRV takes one pass per cycle, each IST one
    triangle test per cycle, DRAM 16 B per cycle (uncached: every fetch from DRAM)."""
    rays = max(c.get("rays", 0), 1)
    passes = c.get("trv_passes", 0) + c.get("lchd_passes", 0) + c.get("rchd_passes", 0) + \
        c.get("post_passes", 0)
    bytes_ = c.get("node_bytes", 0) + c.get("tri_bytes", 0)
    f = cfg.clock_mhz

    def b(per_ray, units):
        return None if per_ray == 0 else units * f / per_ray

    return {
        "passes_per_ray": passes / rays,
        "tri_tests_per_ray": c.get("tri_tests", 0) / rays,
        "fetch_bytes_per_ray": bytes_ / rays,
        "trv_bound_mrps": b(passes / rays, cfg.n_trv),
        "ist_bound_mrps": b(c.get("tri_tests", 0) / rays, cfg.n_ist),
        "uncached_dram_bound_mrps": b(bytes_ / rays, cfg.dram_bytes_per_cycle),
    }


def build_report(*, scene: str, arch: str, resolution: str, frame, cfg: UnitConfig,
                 params: dict, wall_s: dict, backend: str = "model") -> dict:
    all_res = [r for rs in frame.by_kind.values() for r in rs]
    total = sum_counters(all_res)
    per_kind = {}
    for kind, rs in frame.by_kind.items():
        c = sum_counters(rs)
        per_kind[kind] = {"rays": c["rays"], "counters": c, "bounds": bounds(c, cfg, arch)}
    bd = bounds(total, cfg, arch)
    tight = [v for k, v in bd.items() if k.endswith("_mrps") and v is not None]
    rep = {
        "scene": scene,
        "arch": arch,
        "backend": backend,
        "resolution": resolution,
        "rays": {k: v for k, v in frame.rays_by_kind.items()},
        "rays_total": sum(frame.rays_by_kind.values()),
        "cycles": None,        # set by an RTL run
        "clock_mhz": cfg.clock_mhz,
        "mrps": None,          # set by an RTL run: rays / (cycles / clock)
        "mismatches": None,    # set by an RTL run against this model
        "config": {"n_trv": cfg.n_trv, "n_ist": cfg.n_ist, **params},
        "counters": total,
        "passes_by_state": {k: total.get(k, 0) for k in
                            ("trv_passes", "bt_passes", "lchd_passes", "rchd_passes",
                             "post_passes", "ist_jobs") if k in total},
        "bounds": bd,
        "tightest_bound_mrps": min(tight) if tight else None,
        "per_kind": per_kind,
        "primary_hit_rate": float(frame.primary.hit.mean()) if len(frame.primary.hit) else 0.0,
        "wall_s": wall_s,
    }
    return rep


def write_report(path, rep: dict):
    with open(path, "w") as f:
        json.dump(rep, f, indent=2, default=float)
        f.write("\n")


def summary(rep: dict) -> str:
    rays = ", ".join(f"{k} {v}" for k, v in rep["rays"].items())
    bd = rep["bounds"]
    lines = [
        f"scene {rep['scene']}  arch {rep['arch']}  {rep['resolution']}  backend {rep['backend']}",
        f"rays: {rays}  (primary hit rate {100 * rep['primary_hit_rate']:.1f}%)",
        f"per ray: {bd['passes_per_ray']:.2f} TRV passes (all states), {bd['tri_tests_per_ray']:.2f} "
        f"triangle tests, {bd['fetch_bytes_per_ray']:.0f} bytes fetched (uncached)",
    ]
    sb = rep["config"].get("scene_bytes")
    if sb:
        lines.append(f"scene in {rep['config']['storage']} storage: nodes {sb['nodes'] / 1024:,.0f} KiB, "
                     f"triangles {sb['triangles'] / 1024:,.0f} KiB")
    c = rep["config"]
    if c.get("references", c.get("triangles")) != c.get("triangles") or c.get("zero_area_dropped"):
        lines.append(f"bvh: {c['bvh']}: {c['references']:,} triangle references of {c['triangles']:,}")
    b = [f"{k[:-11]} {v:.1f}" for k, v in bd.items() if k.endswith("_bound_mrps") and v]
    lines.append("bounds at %g MHz (MRPS): %s" % (rep["clock_mhz"], ", ".join(b)))
    if rep["mrps"] is not None:
        lines.append(f"cycles {rep['cycles']}  MRPS {rep['mrps']:.2f}  mismatches {rep['mismatches']}")
    lines.append("wall: " + ", ".join(f"{k} {v:.1f}s" for k, v in rep["wall_s"].items()))
    return "\n".join(lines)
