# SPDX-License-Identifier: MIT
"""Golden-model speed: 1280x720 frames of the ~200K-triangle procedural scenes.

Prints, per scene: triangles, BVH build time, rays by kind, trace time and rays/s,
and writes sim_build/bench/model_speed.json.  Target (issue 2): primary + shadow
rays of a 200K-triangle scene at FP 8/23 in under 60 s on the 2-core machine.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from model import bvh, render  # noqa: E402
from model.fp import FP32  # noqa: E402
from model.scene import load_scene  # noqa: E402
from model.traverse import traverse  # noqa: E402


def run(scene_path: Path, res, workers: int, arch: str, depth: int):
    spec = load_scene(scene_path, *res)
    spec.max_depth = 0  # primary + shadow rays, the workload
    t0 = time.time()
    scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
    t1 = time.time()
    times = {}

    def tracer(rays, kind):
        ts = time.time()
        r = traverse(arch, scene, rays, stack_depth=depth, workers=workers)
        times[kind] = times.get(kind, 0.0) + time.time() - ts
        print(f"  {kind:>8}: {len(rays):>8} rays in {times[kind]:6.1f} s "
              f"({len(rays) / times[kind] / 1e3:.0f}K rays/s)", flush=True)
        return r

    frame = render.render(spec, FP32, tracer)
    t2 = time.time()
    return {"scene": spec.name, "triangles": int(len(spec.tris)), "resolution": f"{spec.width}x{spec.height}",
            "arch": arch, "stack_depth": depth, "workers": workers,
            "rays": frame.rays_by_kind, "build_s": t1 - t0, "trace_s": times,
            "frame_s": t2 - t0}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", default="1280x720")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--arch", default="two")
    ap.add_argument("--stack-depth", type=int, default=8)
    ap.add_argument("scenes", nargs="*", default=["forest", "car"])
    a = ap.parse_args()
    res = tuple(int(v) for v in a.res.split("x"))
    out = []
    print(f"model speed, {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{a.workers} workers")
    for name in a.scenes:
        print(f"{name} {a.res}:")
        r = run(ROOT / "scenes" / f"{name}.toml", res, a.workers, a.arch, a.stack_depth)
        total = sum(r["rays"].values())
        print(f"  {r['triangles']} triangles, build {r['build_s']:.1f} s, frame "
              f"(build + primary + shadow + shading) {r['frame_s']:.1f} s, {total} rays"
              f" -> {'PASS' if r['frame_s'] < 60 else 'over'} the 60 s target")
        out.append(r)
    d = ROOT / "sim_build" / "bench"
    d.mkdir(parents=True, exist_ok=True)
    (d / "model_speed.json").write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {d / 'model_speed.json'}")


if __name__ == "__main__":
    main()
