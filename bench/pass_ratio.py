# SPDX-License-Identifier: MIT
"""TRV passes per ray, two-AABB vs single pipeline, per scene (golden-model counters).

Every pass is one trip of a ray through a TRV pipeline; the single pipeline counts
its TRV, LCHD, RCHD and POST passes.  Prints one line per scene and writes
sim_build/bench/pass_ratio.json.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from model import bvh, render  # noqa: E402
from model.fp import FP32  # noqa: E402
from model.scene import SHARED_MESHES, SHARED_SCENES, load_scene  # noqa: E402
from model.traverse import traverse  # noqa: E402

SHARED = SHARED_SCENES


def passes(c):
    return sum(c.get(k, 0) for k in ("trv_passes", "lchd_passes", "rchd_passes", "post_passes"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", default="256x144")
    ap.add_argument("--stack-depth", type=int, default=8)
    a = ap.parse_args()
    w, h = (int(v) for v in a.res.split("x"))
    scenes = [("forest", ROOT / "scenes" / "forest.toml"), ("car", ROOT / "scenes" / "car.toml")]
    tmp = Path(tempfile.mkdtemp())
    if SHARED.is_dir():
        for name, rel in SHARED_MESHES.items():
            p = tmp / f"{name}.toml"
            p.write_text(f'[scene]\nname = "{name}"\n[mesh]\npath = "{SHARED / rel}"\n')
            scenes.append((name, p))
    rows = []
    print(f"{'scene':<12} {'tris':>7} {'two-AABB':>9} {'single':>8} {'ratio':>6}   (TRV passes per primary ray, {a.res})")
    for name, path in scenes:
        spec = load_scene(path, w, h)
        scene = bvh.build_scene(spec.tris, FP32, spec.bvh)
        rays, _, _ = render.camera_rays(spec, FP32)
        r2 = traverse("two", scene, rays, stack_depth=a.stack_depth, workers=os.cpu_count() or 1)
        r1 = traverse("single", scene, rays, stack_depth=a.stack_depth, workers=os.cpu_count() or 1)
        p2, p1 = passes(r2.counters) / len(rays), passes(r1.counters) / len(rays)
        rows.append({"scene": name, "triangles": int(len(spec.tris)), "two_passes_per_ray": p2,
                     "single_passes_per_ray": p1, "ratio": p1 / p2,
                     "two": r2.counters, "single": r1.counters})
        print(f"{name:<12} {len(spec.tris):>7} {p2:>9.2f} {p1:>8.2f} {p1 / p2:>6.2f}")
    d = ROOT / "sim_build" / "bench"
    d.mkdir(parents=True, exist_ok=True)
    (d / "pass_ratio.json").write_text(json.dumps(rows, indent=2) + "\n")
    print(f"wrote {d / 'pass_ratio.json'}")


if __name__ == "__main__":
    main()
