# SPDX-License-Identifier: MIT
"""What accuracy costs, measured against the FP64 reference (make accuracy).

    python -m model.accuracy [--scenes forest,car,shared:bunny,shared] [--res 128x72] [--configs a,b]
                             [--arch two] [--workers 2 | --scheduler FILE|tcp://HOST:PORT]
                             [--rtl 1280x720 [--rtl-scenes forest,car] [--rtl-kinds primary,shadow,steps]]
                             [--area [--lib nangate45]] [--rtl-jobs 2] [--out sim_build/accuracy]

For every scene and numerical configuration (geometry.Numerics: format, box
rounding, BOX_ULPS, triangle test), the golden model traces

* the primary rays, rounded into the configuration's format, against the truth:
  the same camera rays in float64 on the unrounded scene (model/reference.py);
* where the scene has lights, one shadow ray per light from every truth primary
  hit: the same rays (tmin, tmax by render's rule for the configuration's format)
  rounded into the format, against the reference's answer for them in float64;

and reports the error (false misses, false hits, another primitive, t's relative
error; shadow rays wrongly occluded or wrongly lit; hits the box test culled;
the shaded frame's PSNR and differing pixels against the frame shaded from the
reference) beside the work the model counts (TRV passes and triangle tests per
primary ray).

Every configuration also runs ROBUSTNESS.md's cases (model/robustness.py):
right, or what was measured; among them the hard case (T1, T2, T8), a closed
sphere near the origin, 1000 and 100,000 units from it (T8's distance; beyond
FP 5/10's range, which the table says), rays from near its centre through every
vertex and edge midpoint, none of which may leak out.  The configurations are
the FP32 baseline, each factor alone, then combinations.

The time and area columns (tb/tni/sweep.py), where asked for: --rtl WxH runs
every configuration's frames of --rtl-scenes through the whole T&I unit under
Verilator (primary rays, the frame's shadow rays, and "steps": the primary rays
again with every step checked), at the RTL's default depths, in the storage that
makes the configuration's scene smallest: MRPS at 500 MHz, the bounds, DRAM bytes,
L1 hit rates, mismatches, and the wall times of the model alone, the RTL
checking hits and the RTL checking every step.  --rtl-robust traces the ROBUSTNESS
cases that run through a scene (model/robustness.py SCENE_CASES) through each
configuration's RTL, every hit and step checked.  --area maps each configuration's
T&I unit onto --lib (area only, the gate counts' quick flow) and reports a box
unit, the IST, a TRV and the whole unit.  Clock closure per format is make
precision's (synth/precision.py).  Storage changes no answer, so it is not a factor of
the runs: each row gives the scene's bytes and the bytes its primary rays fetch
(node fetches and triangle tests times the record sizes) in every storage of
model/layout.py (full, packed, and quantized where the configuration's boxes are:
box_quant, whose decoded boxes change the work and may change answers).

Each scene's reference is traced here; its runs (a configuration each) and
the configurations' ROBUSTNESS cases are tasks: in this process one after another, each traversal
on --workers processes, or with --scheduler on a dask.distributed cluster whose
scheduler and workers run apart (`dask scheduler --scheduler-file F`, `dask
worker --scheduler-file F` on any machine with this project installed), the
scene and the truth sent to the workers once.  The rows are the same either way.
Every finished job is kept in OUT/cache (JobCache: keyed by the model's source,
the scene, the configuration and the architecture), so a rerun only runs the
jobs that changed; --fresh runs them all.

Writes OUT/results.json, OUT/table.md, OUT/pareto.md (per scene, the
configurations no other one beats on both wrong answers and work per ray; with
--rtl on both wrong answers and MRPS through the RTL, with --area over all the
scenes on both wrong answers and the T&I unit's area) and OUT/pareto.png (the
same, plotted, every point labelled), and prints a line per run.  The frames and
mappings of --rtl and --area are kept too (the mappings by synth/synth.py), so
`make accuracy-full` resumes where it stopped; --cached reports what is kept
without running the rest.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from . import bvh, layout, render
from .cli import UsageError, parse_res
from .fp import Format
from .geometry import BOX_RNE, WATERTIGHT, Numerics, ray_tri
from .rays import ANY, CLOSEST, make_rays
from . import robustness
from .reference import Reference, compare, through_vertices_and_edges
from .scene import SHARED_MESHES, SceneError, load_scene, shared_scene_file
from .traverse import traverse

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "sim_build" / "accuracy"
F815, F817, F813, F812 = Format(8, 15), Format(8, 17), Format(8, 13), Format(8, 12)
F510, F69 = Format(5, 10), Format(6, 9)
BASE = Numerics()
# name -> configuration: the baseline, each factor alone, then combinations
CONFIGS = {
    "fp32": BASE,
    "8/15": Numerics(fmt=F815),
    "5/10": Numerics(fmt=F510),
    "wt": Numerics(tri_test=WATERTIGHT),
    "box-rne": Numerics(box_rounding=BOX_RNE),
    "ulps0": Numerics(box_ulps=0),
    "ulps1": Numerics(box_ulps=1),
    "8/15-wt": Numerics(fmt=F815, tri_test=WATERTIGHT),
    "5/10-wt": Numerics(fmt=F510, tri_test=WATERTIGHT),
    "5/10-wt-rne-ulps0": Numerics(fmt=F510, tri_test=WATERTIGHT, box_rounding=BOX_RNE, box_ulps=0),
    # the box format alone (node boxes and the ray-AABB tests), FP32 triangles
    "box8/15": Numerics(box_fmt=F815),
    "box8/15-wt": Numerics(box_fmt=F815, tri_test=WATERTIGHT),
    "box5/10": Numerics(box_fmt=F510),
    "box5/10-wt": Numerics(box_fmt=F510, tri_test=WATERTIGHT),
    "box5/10-ulps0": Numerics(box_fmt=F510, box_ulps=0),
    # the widest formats whose packed records take 32 bytes: 8/17 triangles (9 x 26
    # bits and a 19-bit id), 16-bit boxes (12 x 16 bits and 63 bits of indices)
    "8/17": Numerics(fmt=F817),
    "8/17-wt": Numerics(fmt=F817, tri_test=WATERTIGHT),
    "8/17+box5/10": Numerics(fmt=F817, box_fmt=F510),
    "8/17+box5/10-wt": Numerics(fmt=F817, box_fmt=F510, tri_test=WATERTIGHT),
    "8/15+box5/10-wt": Numerics(fmt=F815, box_fmt=F510, tri_test=WATERTIGHT),
    # 16-bit boxes with 5/10's bits split 6/9: 1/d flushes only beyond 2^30, not 2^14
    "box6/9": Numerics(box_fmt=F69),
    "8/17+box6/9": Numerics(fmt=F817, box_fmt=F69),
    "8/17+box6/9-wt": Numerics(fmt=F817, box_fmt=F69, tri_test=WATERTIGHT),
    # quantized nodes (storage quantized): child boxes as k-bit counts of a frame of
    # the node's own, decoded into the box format; 32 bytes a node at 8/15, k <= 8
    "box8/15-q8": Numerics(box_fmt=F815, box_quant=8),
    "box8/15-q6": Numerics(box_fmt=F815, box_quant=6),
    "box8/15-q10": Numerics(box_fmt=F815, box_quant=10),
    "8/17+box8/15-q8": Numerics(fmt=F817, box_fmt=F815, box_quant=8),
    "8/17+box8/15-q8-wt": Numerics(fmt=F817, box_fmt=F815, box_quant=8, tri_test=WATERTIGHT),
    "8/17+box5/10-q10-wt": Numerics(fmt=F817, box_fmt=F510, box_quant=10, tri_test=WATERTIGHT),
    # narrower decoded boxes under the same 8-bit grid: a smaller box unit for more tests
    "box8/13-q8": Numerics(box_fmt=F813, box_quant=8),
    "8/17+box8/13-q8-wt": Numerics(fmt=F817, box_fmt=F813, box_quant=8, tri_test=WATERTIGHT),
    "8/17+box8/12-q8-wt": Numerics(fmt=F817, box_fmt=F812, box_quant=8, tri_test=WATERTIGHT),
}


def storage_bytes(scene, res, arch: str) -> dict:
    """Per storage (model/layout.py STORAGES): the scene's bytes (nodes of the
    architecture and triangles) and what the primary rays fetch per ray (node
    fetches and triangle tests times the record sizes; no cache), or why the
    storage cannot hold the scene."""
    out = {}
    rays = max(res.counters["rays"], 1)
    for st in layout.STORAGES:
        if st == "quantized" and not scene.box_quant:
            out[st] = {"error": "the boxes are not quantized (box_quant 0)"}
            continue
        if st != "full":
            try:
                bvh.check_packed(scene.two, len(scene.tris), int(scene.prim_id.max(initial=0)))
            except ValueError as e:
                out[st] = {"error": str(e)}
                continue
        s = replace(scene, storage=st)
        sb = bvh.scene_bytes(s, arch)
        fetch = (res.counters["node_fetches"] * bvh.node_bytes(s, arch)
                 + res.counters["tri_tests"] * layout.record_bytes(layout.TRIANGLE, st, scene.fmt.width))
        out[st] = {"scene_bytes": sb["nodes"] + sb["triangles"], **sb, "fetch_bytes_per_ray": fetch / rays}
    return out


def shadow_rays64(spec, truth, fmt: Format):
    """Shadow rays from the truth's primary hits, one per light (render's rule:
    unnormalised toward the light, tmin = tmin_rel(fmt), tmax = 1 - tmin)."""
    o, d = render.camera_rays64(spec)
    hit = np.nonzero(truth.hit)[0]
    p = o[hit] + truth.t[hit, None] * d[hit]
    tm = render.tmin_rel(fmt)
    org = np.concatenate([p] * len(spec.lights))
    dirn = np.concatenate([lt.position - p for lt in spec.lights])
    return org, dirn, tm, 1.0 - tm


def culled(scene, rays, res, truth, num: Numerics) -> int:
    """Primary rays whose truth primitive the configuration's own triangle test
    accepts (t within the ray's bounds) closer than the answer it gave, or where it
    gave none: the traversal never tested it, its box test culled a hit."""
    pos = np.full(int(scene.prim_id.max()) + 1, -1, dtype=np.int64)
    pos[scene.prim_id] = np.arange(len(scene.prim_id))
    i = np.nonzero(truth.hit)[0]
    tri = scene.tris[pos[truth.prim[i]]]
    with np.errstate(all="ignore"):
        ok, t, _, _ = ray_tri(rays.org[i], rays.dir[i], rays.k[i], rays.shear[i],
                              tri[:, 0], tri[:, 1], tri[:, 2], num)
    ok &= (pos[truth.prim[i]] >= 0) & (t >= rays.tmin[i]) & (t <= rays.tmax[i])
    return int((ok & (~res.hit[i] | (res.t[i] > t))).sum())


def image_error(img: np.ndarray, ref: np.ndarray) -> dict:
    """The 8-bit images (render.to_srgb8) against each other: PSNR in dB (inf when
    equal, None in the JSON) and the pixels that differ in any channel."""
    a, b = render.to_srgb8(img).astype(np.float64), render.to_srgb8(ref).astype(np.float64)
    mse = float(np.mean((a - b) ** 2))
    return {"psnr_db": None if mse == 0 else 10 * math.log10(255.0 ** 2 / mse),     # None: equal
            "pixels_differing": int(np.any(a != b, axis=-1).sum()), "pixels": int(a.shape[0] * a.shape[1])}


def psnr(im: dict) -> str:
    return "equal" if im["psnr_db"] is None else f"{im['psnr_db']:.1f} dB"


AIMED = 4096      # edge- and vertex-aimed rays per scene


def aimed_rays64(tris, eye, n: int = AIMED, seed: int = 2):
    """Rays from the eye through n of the vertices and edge midpoints of tris (a
    fixed sample), unit directions: rays whose answer rests on an edge or a vertex."""
    aims = through_vertices_and_edges(tris)
    aims = aims[np.random.default_rng(seed).choice(len(aims), min(n, len(aims)), replace=False)]
    d = aims - eye
    keep = np.linalg.norm(d, axis=1) > 0
    d = d[keep] / np.linalg.norm(d[keep], axis=1, keepdims=True)
    return np.broadcast_to(eye, d.shape), d


def format_inputs(spec, fmt, ref: Reference, truth, boxes=((None, 0),)) -> dict:
    """What every configuration of one triangle format shares, per (box format, box
    quantization) of boxes: the scene rounded into them (or why it does not fit), the edge- and
    vertex-aimed rays and their truth, the shadow rays' truth (None without lights
    or hits).  The truths depend on the triangle format alone: traced once.

    The aimed rays are on the unit's own inputs: aimed at the rounded scene,
    rounded into the format, and judged against the float64 answer for those same
    rays on that same scene, so that what differs is the unit's own arithmetic at
    edges and vertices, not the rounding of its inputs."""
    out, aims, aimed_truth = {}, None, None
    shadow = ref.trace(*shadow_rays64(spec, truth, fmt)) if spec.lights and truth.hit.any() else None
    for box_fmt, quant in boxes:
        try:
            scene = bvh.scene_for(spec.tris, Numerics(fmt, box_fmt=box_fmt, box_quant=quant),
                                  spec.bvh)
        except ValueError as e:   # the scene does not fit the format
            out[box_fmt, quant] = {"error": str(e)}
            continue
        if aims is None:          # the vertices are the triangle format's, whatever the boxes
            aims = aimed_rays64(scene.tris[np.argsort(scene.prim_id)], np.asarray(spec.camera.eye, dtype=np.float64))
        rays = make_rays(*aims, 0.0, np.inf, CLOSEST, fmt, box_fmt)
        if aimed_truth is None:
            aimed_truth = Reference(scene.tris, scene.prim_id).trace(rays.org, rays.dir, rays.tmin, rays.tmax)
        out[box_fmt, quant] = {"scene": scene, "aimed": (rays, aimed_truth), "shadow_truth": shadow}
    return out


def aimed_run(arch: str, scene, rays, truth, num: Numerics, workers: int) -> dict:
    r = traverse(arch, scene, rays, num, workers=workers)
    c = compare(truth, r.hit, r.t, r.prim)
    return {k: c[k] for k in ("rays", "truth_hits", "false_misses", "false_hits", "other_prim")}


def config_run(name: str, spec, cname: str, num: Numerics, arch: str, workers: int, truth,
               inputs: dict, truth_image=None) -> dict:
    """One scene at one configuration against the truth: a row of the table.
    inputs: format_inputs() of num's formats; truth_image the frame render shades from the
    reference (or None)."""
    t1 = time.time()
    if "error" in inputs:
        return {"scene": name, "config": cname, "numerics": _num(num), "error": inputs["error"]}
    scene, shadow_truth = inputs["scene"], inputs["shadow_truth"]
    rays, _, _ = render.camera_rays(spec, num.fmt, num.box_fmt)
    res = traverse(arch, scene, rays, num, workers=workers)
    row = {"scene": name, "config": cname, "numerics": _num(num),
           "primary": compare(truth, res.hit, res.t, res.prim) | {"culled": culled(scene, rays, res, truth, num)},
           "work": {"trv_passes_per_ray": res.counters["trv_passes"] / len(rays),
                    "tri_tests_per_ray": res.counters["tri_tests"] / len(rays)},
           "storage": storage_bytes(scene, res, arch)}
    row["aimed"] = aimed_run(arch, scene, *inputs["aimed"], num, workers)
    if truth_image is not None:
        img = render.render(spec, num.fmt, lambda r, kind: res if kind == "primary"
                            else traverse(arch, scene, r, num, workers=workers), num.box_fmt).image
        row["image"] = image_error(img, truth_image)
    if shadow_truth is not None:
        org, dirn, tmin, tmax = shadow_rays64(spec, truth, num.fmt)
        sr = traverse(arch, scene, make_rays(org, dirn, tmin, tmax, ANY, num.fmt, num.box_fmt), num,
                      workers=workers)
        st = shadow_truth
        row["shadow"] = {"rays": len(st.hit), "occluded": int(st.hit.sum()),
                         "wrongly_occluded": int((sr.hit & ~st.hit).sum()),
                         "wrongly_lit": int((~sr.hit & st.hit).sum())}
    row["seconds"] = round(time.time() - t1, 1)
    return row


def row_line(row: dict) -> str:
    if "error" in row:
        return f"  {row['config']:<18} skipped: {row['error']}"
    p, s = row["primary"], row.get("shadow")
    return (f"  {row['config']:<18} primary: {p['false_misses']} false misses, {p['false_hits']} false hits, "
            f"{p['other_prim']} other prim, {p['culled']} culled, t rel p99 {p['t_rel_p99']:.1e}"
            + (f"; aimed {row['aimed']['false_misses']} false misses" if "aimed" in row else "")
            + (f"; image {psnr(row['image'])}" if "image" in row else "")
            + (f"; shadow: {s['wrongly_occluded']} wrongly occluded, {s['wrongly_lit']} wrongly lit"
               if s else "") + f" ({row['seconds']:.0f} s)")


def job_code() -> tuple:
    """The functions of this module whose results the cache keeps (JobCache)."""
    return (storage_bytes, shadow_rays64, culled, image_error, aimed_rays64, format_inputs, aimed_run,
            config_run, run_scene, robustness_run, _num)


class JobCache:
    """Finished rows, one file per job (scene x configuration, or a configuration's
    ROBUSTNESS cases), keyed by what decides the row: the model's source, the
    scene (its triangles, materials, camera, lights, resolution), the
    configuration's numerics and the architecture.  A rerun only runs the jobs
    whose key is new; None: no cache.  The model's source: every module of the
    model but this one, and of this one the code the jobs run (job_code()), not
    its reports or its list of configurations."""

    def __init__(self, folder: Path | None):
        self.folder = folder
        import inspect
        src = b"".join(p.read_bytes() for p in sorted(Path(__file__).parent.glob("*.py"))
                       if p.name != Path(__file__).name)
        src += "".join(inspect.getsource(f) for f in job_code()).encode() + repr(AIMED).encode()
        self.model = hashlib.sha1(src).hexdigest()

    @staticmethod
    def scene_key(spec) -> str:
        h = hashlib.sha1()
        for a in (spec.tris, spec.mat):
            h.update(np.ascontiguousarray(a).tobytes())
        h.update(repr((spec.materials, spec.camera, spec.lights, spec.width, spec.height,
                       spec.max_depth, spec.bvh)).encode())
        return h.hexdigest()

    def _path(self, parts, model: bool) -> Path:
        key = hashlib.sha1(json.dumps([self.model, *parts] if model else ["own", *parts],
                                      sort_keys=True).encode()).hexdigest()[:20]
        return self.folder / f"{key}.json"

    def get(self, *parts, model: bool = True):
        """The row kept under parts; model False: keyed by the parts alone, which
        carry their own digest of the source (an RTL frame: sweep.source_digest)."""
        if self.folder is None:
            return None
        p = self._path(parts, model)
        return json.loads(p.read_text()) if p.is_file() else None

    def put(self, row: dict, *parts, model: bool = True):
        if self.folder is not None:
            self.folder.mkdir(parents=True, exist_ok=True)
            self._path(parts, model).write_text(json.dumps(row) + "\n")


def run_scene(name: str, spec, configs: dict, arch: str, runner, log,
              cache: JobCache | None = None) -> list[dict]:
    """Every configuration on one scene: the reference here, the runs on the
    runner; the cache's rows where it has them (and no reference if it has all)."""
    t0 = time.time()
    cache = cache or JobCache(None)
    skey = cache.scene_key(spec)
    parts = {c: ("scene", name, skey, c, _num(num), arch) for c, num in configs.items()}
    have = {c: cache.get(*parts[c]) for c in configs}
    for c, row in have.items():
        if row is not None:
            log(row_line(row) + " (cached)")
    configs = {c: num for c, num in configs.items() if have[c] is None}
    if not configs:
        return [have[c] for c in have]
    ref = Reference(spec.tris)
    truth = ref.trace(*render.camera_rays64(spec))
    inputs = {}
    for fmt in dict.fromkeys(num.fmt for num in configs.values()):
        boxes = dict.fromkeys((num.box_fmt, num.box_quant) for num in configs.values() if num.fmt == fmt)
        for (box_fmt, quant), v in format_inputs(spec, fmt, ref, truth, tuple(boxes)).items():
            inputs[fmt, box_fmt, quant] = v
    # the truth's frame: every ray render shades (shadows, reflections) in float64
    image = render.render(spec, None, lambda r, kind: truth if kind == "primary"
                          else ref.trace(r.org, r.dir, r.tmin, r.tmax)).image
    log(f"{name}: {len(spec.tris):,} triangles, {len(truth.hit):,} primary rays; reference, the "
        f"{len(inputs)} formats' scenes and aimed rays {time.time() - t0:.1f} s")
    spec_h, truth_h, image_h = runner.share(spec), runner.share(truth), runner.share(image)
    inputs_h = {fmt: runner.share(v) for fmt, v in inputs.items()}
    jobs = [(name, spec_h, cname, num, arch, runner.workers, truth_h,
             inputs_h[num.fmt, num.box_fmt, num.box_quant], image_h)
            for cname, num in configs.items()]

    def done(row):
        cache.put(row, *parts[row["config"]])
        log(row_line(row))
    rows = {r["config"]: r for r in runner.map(config_run, jobs, done)}
    return [have[c] if have[c] is not None else rows[c] for c in have]


def robustness_run(cname: str, num: Numerics) -> dict:
    t = time.time()
    res = robustness.run(num)
    return {"config": cname, "numerics": _num(num), "cases": res, "wrong": robustness.wrong_cases(res),
            "seconds": round(time.time() - t, 1)}


class LocalRunner:
    """The runs one after another in this process, each traversal on ``workers``
    processes."""

    def __init__(self, workers: int):
        self.workers = workers

    def share(self, value):
        return value

    def close(self):
        pass

    def map(self, fn, jobs: list, done=None, parallel: int = 1) -> list:
        """fn(*job) for every job, in order; parallel > 1: that many processes
        at once (for jobs of one process each: the RTL frames and the mappings)."""
        if parallel <= 1 or len(jobs) <= 1:
            out = []
            for job in jobs:
                out.append(fn(*job))
                if done:
                    done(out[-1])
            return out
        from concurrent.futures import ProcessPoolExecutor, as_completed
        out: list = [None] * len(jobs)
        with ProcessPoolExecutor(min(parallel, len(jobs))) as pool:
            futs = {pool.submit(fn, *job): i for i, job in enumerate(jobs)}
            for f in as_completed(futs):
                out[futs[f]] = f.result()
                if done:
                    done(out[futs[f]])
        return out


class DaskRunner:
    """The runs as tasks of a dask.distributed cluster (a scheduler and workers
    started apart, for example `dask scheduler --scheduler-file F` and `dask worker
    --scheduler-file F`): the scene and the truth sent to the
    workers once; each traversal in one process (the cluster's workers run side by
    side); rows in the order of the jobs, each reported as it ends."""
    workers = 1

    def __init__(self, where: str, timeout: float = 20.0):
        try:
            from dask.distributed import Client
        except ImportError:
            raise SystemExit("accuracy: --scheduler needs dask.distributed (make setup installs it)")
        try:
            if "://" not in where:
                if not Path(where).is_file():
                    raise SystemExit(f"accuracy: --scheduler {where}: no such scheduler file "
                                     "(give the file `dask scheduler --scheduler-file` wrote, or tcp://HOST:PORT)")
                self.client = Client(scheduler_file=where, timeout=timeout)
            else:
                self.client = Client(where, timeout=timeout)
        except (OSError, ValueError, TimeoutError) as e:
            raise SystemExit(f"accuracy: --scheduler {where}: cannot reach a dask scheduler ({e})")

    def share(self, value):
        # in a list: scatter sends a dict's values apart under its keys as names,
        # which two dicts with the same keys would share
        return self.client.scatter([value], broadcast=True)[0]

    def map(self, fn, jobs: list, done=None, parallel: int = 1) -> list:
        from dask.distributed import as_completed
        futs = [self.client.submit(fn, *job, pure=False) for job in jobs]
        index = {f.key: i for i, f in enumerate(futs)}
        out: list = [None] * len(futs)
        for f in as_completed(futs):
            out[index[f.key]] = f.result()
            if done:
                done(out[index[f.key]])
        return out

    def close(self):
        self.client.close()


def _num(num: Numerics) -> dict:
    d = asdict(num)
    d["fmt"] = num.fmt.name
    d["box_fmt"] = num.bfmt.name
    return d


def case_cell(c: dict) -> str:
    """One ROBUSTNESS case's cell: "right", or the counts that show what is not."""
    if c["right"]:
        return "right"
    if "leaks" in c:
        return "leaks " + ", ".join(f"{v:,} at {k}" for k, v in c["leaks"].items())
    if "culled" in c:
        return f"{c['culled']:,} of {c['hits']:,} hits culled"
    if "self_hits" in c:
        return f"{c['self_hits']} of {c['rays']:,} self-hits"
    if "least_hit_fraction" in c:
        return f"hits {100 * c['least_hit_fraction']:.1f}%, t err p99 {c['t_err_p99']:.1e}"
    return "wrong" + "".join(f", {k} {v}" for k, v in c.items() if k != "right")


def table_md(rep: dict) -> str:
    lines = [f"# Accuracy against the FP64 reference ({rep['res']}, {rep['arch']})", "",
             "Primary rays rounded into each configuration's format against the same camera rays "
             "in float64 on the unrounded scene; shadow rays from the truth's hits, the same rays in "
             "both. t rel: |t - t_ref| / t_ref over rays both hit. Culled hits: primary rays whose truth "
             "primitive the configuration's own triangle test accepts closer than its answer (the box "
             "test culled it). Aimed: rays from the eye through a sample of the rounded mesh's vertices "
             f"and edge midpoints ({AIMED:,} a scene), rounded into the format, against the float64 answer "
             "for those rays on that rounded scene (the unit's own errors at edges and vertices). "
             "Image: the frame shaded from the configuration's rays (its own hits, "
             "shadow and reflection rays) against the one shaded from the reference's, 8-bit sRGB. "
             "Work: the model's counters per primary ray. "
             + ("Time through the RTL and area: the sections at the end." if rep.get("rtl") or rep.get("area")
                else "Cycles, clock and area: not in this run (--rtl RES, --area; make sim, make precision)."),
             ""]
    if rep.get("robustness"):
        offsets = list(dict.fromkeys(k for r in rep["robustness"] for k in r["cases"]["T1-T2-T8"]["leaks"]))
        c0 = rep["robustness"][0]["cases"]["T1-T2-T8"]
        lines += ["## The hard case: rays from inside a closed sphere through its vertices and edges", "",
                  f"Rays that leak out (miss), of {c0['rays'] // max(1, len(c0['leaks'])):,} per sphere "
                  "(ROBUSTNESS T1, T2, T8; "
                  "model/robustness.py; the reference lets none out, tests/test_reference.py).", "",
                  "| config | " + " | ".join(f"sphere at {o}" for o in offsets) + " |",
                  "|---|" + "---|" * len(offsets)]
        for r in rep["robustness"]:
            leaks = r["cases"]["T1-T2-T8"]["leaks"]
            lines.append(f"| {r['config']} | " + " | ".join(f"{leaks[o]:,}" if o in leaks else "out of range"
                                                             for o in offsets) + " |")
        lines.append("")
    if rep.get("robustness"):
        cases = list(rep["robustness"][0]["cases"])
        lines += ["## ROBUSTNESS.md's cases per configuration (model/robustness.py)", "",
                  "right: the behaviour ROBUSTNESS.md calls right; otherwise what was measured.", "",
                  "| config | " + " | ".join(cases) + " |", "|---|" + "---|" * len(cases)]
        for r in rep["robustness"]:
            lines.append(f"| {r['config']} | " + " | ".join(case_cell(r["cases"][c]) for c in cases) + " |")
        lines.append("")
    for scene in dict.fromkeys(r["scene"] for r in rep["rows"]):
        lines += [f"## {scene}", "",
                  "| config | format | box format | box rounding | BOX_ULPS | test | false misses | false hits | "
                  "other prim | culled hits | t rel median | t rel p99 | t rel max | shadow wrongly occluded | "
                  "shadow wrongly lit | aimed false misses | aimed false hits | image PSNR | pixels differing | "
                  "TRV passes/ray | tri tests/ray | scene KiB full / packed / quantized | "
                  "fetch B/ray full / packed / quantized |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for r in rep["rows"]:
            if r["scene"] != scene:
                continue
            n = r["numerics"]
            quant = f", q{n['box_quant']}" if n.get("box_quant") else ""
            head = (f"| {r['config']} | {n['fmt']} | {n['box_fmt']}{quant} | {n['box_rounding']} | {n['box_ulps']} | "
                    f"{n['tri_test']} |")
            if "error" in r:
                lines.append(head + f" skipped: {r['error']} |" + " |" * 16)
                continue
            p, s, w, im = r["primary"], r.get("shadow"), r["work"], r.get("image")
            sh = f"{s['wrongly_occluded']} | {s['wrongly_lit']}" if s else "- | -"
            ic = f"{psnr(im)} | {im['pixels_differing']:,}" if im else "- | -"
            am = r.get("aimed")
            ic = (f"{am['false_misses']} | {am['false_hits']}" if am else "- | -") + " | " + ic
            lines.append(head + f" {p['false_misses']} | {p['false_hits']} | {p['other_prim']} | {p['culled']} | "
                         f"{p['t_rel_median']:.1e} | {p['t_rel_p99']:.1e} | {p['t_rel_max']:.1e} | {sh} | {ic} | "
                         f"{w['trv_passes_per_ray']:.2f} | {w['tri_tests_per_ray']:.2f} | {storage_cells(r)} |")
        lines.append("")
    return "\n".join(lines + robust_rtl_md(rep) + rtl_md(rep) + area_md(rep))


def robust_rtl_md(rep: dict) -> list[str]:
    """The section of table.md on ROBUSTNESS.md's scene cases through each
    configuration's RTL, beside what the model measured for them."""
    runs = rep.get("rtl_robustness", [])
    if not runs:
        return []
    model = {r["config"]: r["cases"] for r in rep.get("robustness", [])}
    cases = list(runs[0]["cases"])
    lines = ["## ROBUSTNESS.md's scene cases through the RTL (tb/tni/sweep.py robust_job)", "",
             f"Each configuration's T&I unit (the build its frames run on, architecture {runs[0]['arch']}) "
             "traces the cases' rays through their scenes, every hit and step checked against the model; "
             "a ray not answered exactly once counts as a mismatch.  right: the behaviour ROBUSTNESS.md "
             "calls right; otherwise what the RTL's answers show.  As the model: the same cases right "
             "and wrong as the model's run of them (the section above).", "",
             "| config | storage | runs | rays | mismatches | " + " | ".join(cases) + " | as the model |",
             "|---|---|---|---|---|" + "---|" * len(cases) + "---|"]
    for r in runs:
        m = model.get(r["config"])
        same = "-" if m is None else ("yes" if all(m[c]["right"] == r["cases"][c]["right"] for c in cases)
                                      else "no: " + ", ".join(c for c in cases
                                                              if m[c]["right"] != r["cases"][c]["right"]))
        lines.append(f"| {r['config']} | {r['storage']} | {r['runs']} | {r['rays']:,} | {r['mismatches']} | "
                     + " | ".join(case_cell(r["cases"][c]) for c in cases) + f" | {same} |")
    return lines + [""]


def rtl_md(rep: dict) -> list[str]:
    """The RTL frames' section of table.md: per scene and configuration, MRPS of each
    ray kind, the bound and its use, DRAM bytes, L1 hit rates, mismatches and the
    wall times."""
    frames = rep.get("rtl", [])
    if not frames:
        return []
    by = {(f["scene"], f["config"], f["kind"]): f for f in frames}
    lines = [f"## Time through the RTL ({rep['rtl_res']})", "",
             "Each frame through the whole T&I unit under Verilator (tb/tni/sweep.py: the bench's default "
             "build, 4 TRVs and one IST, at the RTL's default depths, in the storage that makes the "
             "configuration's scene smallest); MRPS at 500 MHz; the DRAM model 16 bytes a cycle after "
             "50 cycles. Bound: the tightest of the TRV, IST and DRAM bounds and the share of it reached. "
             "Mismatches: hits (and in the steps frame every step) against the golden model. Wall "
             "seconds: the model alone on the primary rays (one process), the RTL frame checking hits, "
             "the RTL frame checking every step; contended when jobs ran side by side.", ""]
    for scene in dict.fromkeys(f["scene"] for f in frames):
        lines += [f"### {scene}", "",
                  "| config | storage | box / IST stages | primary MRPS (bound, use) | shadow MRPS (bound, use) | "
                  "primary DRAM B/ray | L1 node / tri | mismatches | wall s: model / RTL hits / RTL steps |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for c in dict.fromkeys(f["config"] for f in frames if f["scene"] == scene):
            pr, sh, st = (by.get((scene, c, k)) for k in ("primary", "shadow", "steps"))
            first = pr or sh or st

            def mr(f):
                return "-" if f is None else (f"{f['mrps']:.2f} ({f['tightest_bound']} "
                                              f"{100 * f['utilisation']:.1f}%)")
            mism = sum(f["mismatches"] for f in (pr, sh, st) if f)
            l1 = (f"{100 * pr['node_l1_hit_rate']:.2f}% / {100 * pr['tri_l1_hit_rate']:.2f}%"
                  if pr and pr["node_l1_hit_rate"] is not None else "-")
            wall = " / ".join("-" if v is None else f"{v:.0f}" if v >= 10 else f"{v:.1f}"
                              for v in ((pr or {}).get("model_s"), (pr or {}).get("rtl_run_s"),
                                        (st or {}).get("rtl_run_s")))
            dram = "-" if pr is None else f"{pr['dram_bytes_per_ray']:.1f}"
            lines.append(f"| {c} | {first['storage']} | {first['box_stages']} / {first['ist_stages']} | {mr(pr)} | "
                         f"{mr(sh)} | {dram} | {l1} | {mism} | {wall} |")
        lines.append("")
    return lines


def area_md(rep: dict) -> list[str]:
    """The area section of table.md: each configuration's T&I unit and its parts."""
    rows = rep.get("area", [])
    if not rows:
        return []
    base = next((a for a in rows if a["config"] == "fp32"), None)
    lines = [f"## Area ({rows[0]['lib']}, mapped for 500 MHz)", "",
             "The two-AABB T&I unit of each configuration (4 TRVs, one IST, the L1s) at the RTL's default "
             "depths, in the storage of its RTL frames, mapped by synth/synth.py the quick, area-only way "
             "(the hierarchy kept, yosys's fast ABC mapping then the library's cells): the gate counts' "
             "flow, not the timed flow of make timing and make precision, which maps harder (its areas came "
             "out about 10% smaller on the two T&I units mapped both ways) and times the paths. Parts: one instance each, "
             "with what it instantiates (the TRV holds its box unit). Storage: the register arrays (ray "
             "buffers, FIFOs, caches) as bits, apart from the logic."
             + (" x fp32: the box unit's area over fp32's." if base else ""), "",
             "| config | format / box format | storage | box unit um2 | IST um2 | TRV um2 | T&I unit um2 | "
             "logic um2 | FFs | storage bits |" + (" box unit x fp32 |" if base else ""),
             "|---|---|---|---|---|---|---|---|---|---|" + ("---|" if base else "")]
    for a in rows:
        pt = a["parts_um2"]
        ratio = f" {pt['box unit'] / base['parts_um2']['box unit']:.2f}x |" if base else ""
        lines.append(f"| {a['config']} | {a['format']} / {a['box_format']} | {a['storage']} | {pt['box unit']:,.0f} | "
                     f"{pt['IST']:,.0f} | "
                     f"{pt['TRV']:,.0f} | {a['area_um2']:,.0f} | {a['logic_um2']:,.0f} | {a['flip_flops']:,} | "
                     f"{a['storage_bits']:,} |{ratio}")
    lines.append("")
    return lines


def storage_cells(r: dict) -> str:
    """The table's two storage cells of a row: scene KiB and fetch bytes per ray,
    full / packed / quantized ("-" where a storage does not hold the scene)."""
    st = r.get("storage", {})

    def cell(key, f):
        return " / ".join("-" if "error" in st.get(s, {"error": 1}) else f(st[s][key]) for s in layout.STORAGES)
    return cell("scene_bytes", lambda v: f"{v / 1024:,.0f}") + " | " + \
        cell("fetch_bytes_per_ray", lambda v: f"{v:,.0f}")


def wrong(r: dict) -> int:
    """A run's wrong answers: primary false misses, false hits and other primitives,
    shadow rays wrongly occluded or lit."""
    p, s = r["primary"], r.get("shadow") or {}
    return p["false_misses"] + p["false_hits"] + p["other_prim"] + s.get("wrongly_occluded", 0) \
        + s.get("wrongly_lit", 0)


def work(r: dict) -> float:
    """A run's work per primary ray: TRV passes plus triangle tests."""
    return r["work"]["trv_passes_per_ray"] + r["work"]["tri_tests_per_ray"]


def front(points: list[dict]) -> list[dict]:
    """The points no other point beats on both "wrong" and "cost" (at least as
    good on both, better on one; lower is better), fewest wrong answers first."""
    def key(q):
        return q["wrong"], q["cost"]
    return sorted((q for q in points if not any(
        o["wrong"] <= q["wrong"] and o["cost"] <= q["cost"] and key(o) != key(q) for o in points)), key=key)


def work_points(rows: list[dict]) -> dict[str, list[dict]]:
    """Per scene, every run as a point: its wrong answers and its work per ray."""
    out: dict[str, list[dict]] = {}
    for r in rows:
        if "error" not in r:
            out.setdefault(r["scene"], []).append({"config": r["config"], "wrong": wrong(r), "cost": work(r),
                                                   "x": work(r), "row": r})
    return out


def mrps_points(rep: dict) -> dict[str, list[dict]]:
    """Per scene of the RTL frames, every configuration with a primary frame: its
    wrong answers (the model's, at the sweep's resolution) and its primary MRPS
    through the RTL (cost: -MRPS, more is better)."""
    wrongs = {(r["scene"], r["config"]): wrong(r) for r in rep["rows"] if "error" not in r}
    out: dict[str, list[dict]] = {}
    for f in rep.get("rtl", []):
        if f["kind"] == "primary" and (f["scene"], f["config"]) in wrongs:
            out.setdefault(f["scene"], []).append({"config": f["config"], "wrong": wrongs[f["scene"], f["config"]],
                                                   "cost": -f["mrps"], "x": f["mrps"]})
    return out


def area_points(rep: dict) -> list[dict]:
    """Every configuration whose T&I unit was mapped: its wrong answers over all the
    scenes and the unit's area (um2)."""
    total: dict[str, int] = {}
    for r in rep["rows"]:
        if "error" not in r:
            total[r["config"]] = total.get(r["config"], 0) + wrong(r)
    return [{"config": a["config"], "wrong": total[a["config"]], "cost": a["area_um2"], "x": a["area_um2"]}
            for a in rep.get("area", []) if a["config"] in total]


def pareto(rows: list[dict]) -> dict[str, list[dict]]:
    """Per scene, the runs that no other run of the scene beats on both wrong() and
    work() (at least as good on both, better on one), fewest wrong answers first."""
    return {scene: [q["row"] for q in front(pts)] for scene, pts in work_points(rows).items()}


def cost_panels(rep: dict) -> list[tuple]:
    """(title, points, what the cost is, how to print it) for every front of the
    report: per scene against work; against MRPS through the RTL per scene of its
    frames; over all scenes against the T&I unit's area."""
    def f2(x):
        return f"{x:.2f}"
    out = [(f"{scene}: work", pts, "TRV passes + tri tests per primary ray", f2)
           for scene, pts in work_points(rep["rows"]).items()]
    out += [(f"{scene}: through the RTL at {rep.get('rtl_res')}", pts, "primary MRPS at 500 MHz (more is better)",
             f2) for scene, pts in mrps_points(rep).items()]
    if area_points(rep):
        out.append(("all scenes: area", area_points(rep), "T&I unit um2", lambda x: f"{x:,.0f}"))
    return out


def pareto_md(rep: dict) -> str:
    lines = [f"# The configurations no other beats on both wrong answers and cost ({rep['res']})", "",
             "Wrong answers: primary false misses, false hits and other primitives, shadow rays wrongly "
             "occluded or lit (the model's, against the FP64 reference). Costs: work (TRV passes plus "
             "triangle tests per primary ray, the model's counters); where the sweep ran them, MRPS of the "
             "primary rays through the RTL (more is better) and the T&I unit's area.", ""]
    for title, pts, col, fmt in cost_panels(rep):
        lines += [f"## {title}", "", f"| config | wrong answers | {col} |", "|---|---|---|"]
        lines += [f"| {q['config']} | {q['wrong']} | {fmt(q['x'])} |" for q in front(pts)]
        lines.append("")
    return "\n".join(lines)


def _panel(d, box, title: str, points: list[dict], xlabel: str, fmt):
    """One panel of pareto.png: every point (x across, wrong answers up, log scale,
    0 at the bottom) labelled, the front (front()) joined and in blue."""
    x0, y0, pw, ph = box
    fr = front(points)
    xs = [q["x"] for q in points]
    lo, hi = min(xs), max(xs)
    hi = hi if hi > lo else lo + 1.0
    ymax = math.log10(1 + max(q["wrong"] for q in points)) or 1.0
    L, R, T, B = x0 + 50, x0 + pw - 20, y0 + 24, y0 + ph - 40

    def xy(q):
        return (L + (R - L) * (q["x"] - lo) / (hi - lo), B - (B - T) * math.log10(1 + q["wrong"]) / ymax)
    d.rectangle((L, T, R, B), outline="black")
    d.text((x0 + 8, y0 + 4), title, fill="black")
    d.text((L, B + 6), fmt(lo), fill="black")
    d.text((R - 40, B + 6), fmt(hi), fill="black")
    d.text((L + (R - L) // 2 - 60, B + 20), xlabel, fill="black")
    d.text((x0 + 4, T), f"{10 ** ymax - 1:.0f}", fill="black")
    d.text((x0 + 4, B - 10), "0", fill="black")
    blue, grey = (50, 110, 190), (130, 130, 130)
    d.line([xy(q) for q in sorted(fr, key=lambda q: q["x"])], fill=blue, width=2)
    for q in points:
        x, y = xy(q)
        d.ellipse((x - 3, y - 3, x + 3, y + 3), fill=blue if any(f is q for f in fr) else grey)
    spots: dict = {}          # the points at one spot share a label; the front's first
    for q in sorted(points, key=lambda q: (not any(f is q for f in fr), q["x"])):
        x, y = xy(q)
        spots.setdefault((round(x), round(y)), []).append(q)
    placed: list = []
    for (x, y), qs in spots.items():
        ly = y - 14
        while any(abs(ly - py) < 11 and abs(x - px) < 110 for px, py in placed) and ly > T - 200:
            ly -= 11          # above the labels already there
        placed.append((x, ly))
        on_front = any(f is qs[0] for f in fr)
        label = ", ".join(q["config"] for q in qs)
        width = d.textlength(label)
        lx = x + 5 if x + 5 + width <= x0 + pw - 4 else max(x0 + 4, x - 5 - width)   # left of the point near the edge
        if ly < y - 14:           # lifted above others: a leader line to its point
            d.line((x, y, lx if lx > x else lx + width, ly + 10), fill=(215, 215, 215))
        d.text((lx, ly), label, fill=blue if on_front else grey)


def pareto_png(rep: dict, path: Path, panel=(520, 380)):
    """A panel per scene of wrong answers against work per ray; where the sweep ran
    them, one per scene against MRPS through the RTL, and one against the T&I
    unit's area."""
    from PIL import Image, ImageDraw
    panels = cost_panels(rep)
    cols = min(2, max(1, len(panels)))
    rows_n = (len(panels) + cols - 1) // cols
    pw, ph = panel
    im = Image.new("RGB", (pw * cols, ph * rows_n + 24), "white")
    d = ImageDraw.Draw(im)
    d.text((8, 6), f"Wrong answers against the FP64 reference ({rep['res']}) vs cost; "
                   "blue: the front, grey: the rest", fill="black")
    for k, (title, pts, xlabel, fmt) in enumerate(panels):
        _panel(d, ((k % cols) * pw, 24 + (k // cols) * ph, pw, ph), title, pts, xlabel, fmt)
    im.save(path)


# the RTL frames' kinds (tb/tni/sweep.py rtl_job); steps: the primary rays with every step checked
RTL_KINDS = ("primary", "shadow", "steps")


def rtl_line(f: dict) -> str:
    return (f"  rtl {f['scene']} {f['config']:<18} {f['kind']:<7} {f['mrps']:7.2f} MRPS ({f['tightest_bound']} "
            f"{100 * f['utilisation']:.1f}%), {f['storage']}, {f['mismatches']} mismatches "
            f"({f['rtl_run_s']:.0f} s)")


def rtl_frames(scenes: list[str], res, kinds: list[str], configs: dict, arch: str, runner,
               cache: JobCache, parallel: int, run: bool = True) -> list[dict]:
    """Every configuration's frames through the RTL (tb/tni/sweep.py rtl_job), the
    cache's where it has them (keyed by the RTL's and the benches' sources too);
    run False: the cache's alone, the others counted and left out."""
    from tb.tni import sweep
    digest = sweep.source_digest()
    keys = {}
    texts = {s: hashlib.sha1((ROOT / "scenes" / f"{s}.toml").read_bytes()).hexdigest() for s in scenes}
    for c, num in configs.items():          # a configuration's frames together: rows complete in order
        for s in scenes:
            for k in kinds:
                keys[s, c, k] = ("rtl", s, texts[s], list(res), c, _num(num), arch, k, digest)
    have = {j: cache.get(*key, model=False) for j, key in keys.items()}
    for f in (f for f in have.values() if f is not None):
        print(rtl_line(f) + " (cached)", flush=True)
    # one frame at a time in this process: its progress on stderr
    progress = parallel == 1 and isinstance(runner, LocalRunner)
    jobs = [(s, res, c, configs[c], arch, k, progress) for (s, c, k), f in have.items() if f is None]
    if jobs and not run:
        print(f"accuracy: {len(jobs)} of {len(keys)} frames through the RTL not run yet, left out (--cached)",
              flush=True)
        return [f for f in have.values() if f is not None]
    if jobs:
        print(f"accuracy: {len(jobs)} frames through the RTL at {res[0]}x{res[1]} ({parallel} at a time)",
              flush=True)

    def done(f):
        cache.put(f, *keys[f["scene"], f["config"], f["kind"]], model=False)
        print(rtl_line(f), flush=True)
    new = {(f["scene"], f["config"], f["kind"]): f for f in runner.map(sweep.rtl_job, jobs, done, parallel)}
    return [have[j] if have[j] is not None else new[j] for j in keys]


def rtl_robustness(configs: dict, arch: str, runner, cache: JobCache, parallel: int,
                   run: bool = True) -> list[dict]:
    """Every configuration's ROBUSTNESS scene cases through its RTL (tb/tni/sweep.py
    robust_job), the cache's where it has them (keyed by the frames' sources and the
    cases'); run False: the cache's alone."""
    from tb.tni import sweep
    digest = (sweep.source_digest(), sweep.robust_digest())
    keys = {c: ("rtl-robust", c, _num(num), arch, *digest) for c, num in configs.items()}
    have = {c: cache.get(*k, model=False) for c, k in keys.items()}

    def line(r, note=""):
        print(f"  rtl robustness {r['config']:<18} " + (f"wrong: {', '.join(r['wrong'])}" if r["wrong"] else
              "all right") + f", {r['rays']:,} rays, {r['mismatches']} mismatches ({r['seconds']:.0f} s){note}",
              flush=True)
    for r in (r for r in have.values() if r is not None):
        line(r, " (cached)")
    jobs = [(c, configs[c], arch) for c, r in have.items() if r is None]
    if jobs and not run:
        print(f"accuracy: {len(jobs)} of {len(keys)} configurations' ROBUSTNESS cases not run through the RTL "
              "yet, left out (--cached)", flush=True)
        return [r for r in have.values() if r is not None]
    if jobs:
        print(f"accuracy: {len(jobs)} configurations' ROBUSTNESS cases through the RTL ({parallel} at a time)",
              flush=True)

    def done(r):
        cache.put(r, *keys[r["config"]], model=False)
        line(r)
    new = {r["config"]: r for r in runner.map(sweep.robust_job, jobs, done, parallel)}
    return [have[c] if have[c] is not None else new[c] for c in configs if c in new or have[c] is not None]


def area_rows(configs: dict, arch: str, lib: str, runner, parallel: int, run: bool = True) -> list[dict]:
    """Every configuration's T&I unit mapped (tb/tni/sweep.py area_job; one mapping
    per distinct build, kept by synth/synth.py); run False: the kept mappings alone."""
    from tb.tni import sweep
    builds: dict = {}
    key = {c: json.dumps(sweep.top_params(num, arch)) for c, num in configs.items()}
    for c in configs:
        builds.setdefault(key[c], []).append(c)

    def done(r):
        print(f"  area {r['config']:<18} {r['area_um2']:,.0f} um2, box unit {r['parts_um2']['box unit']:,.0f}"
              + (" (kept)" if r["reused"] else f" ({r['seconds']:.0f} s)"), flush=True)
    jobs = [(cs[0], configs[cs[0]], arch, lib) for cs in builds.values()]
    if not run:
        got = {j[0]: sweep.area_job(*j, run=False) for j in jobs}
        left = [c for c, r in got.items() if r is None]
        if left:
            print(f"accuracy: {len(left)} of {len(jobs)} T&I units not mapped yet, left out (--cached)", flush=True)
    else:
        print(f"accuracy: {len(jobs)} T&I units to map on {lib} ({parallel} at a time)", flush=True)
        got = {r["config"]: r for r in runner.map(sweep.area_job, jobs, done, parallel)}
    return [got[builds[key[c]][0]] | {"config": c} for c in configs if got[builds[key[c]][0]] is not None]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="accuracy")
    ap.add_argument("--scenes", default="forest,car",
                    help="scene names in scenes/, paths of scene files, shared:NAME for a mesh of "
                         "../shared/scenes (one light), or shared for all of them (comma list)")
    ap.add_argument("--res", default="128x72", help="WxH of the primary rays")
    ap.add_argument("--configs", default=",".join(CONFIGS), help=f"of: {', '.join(CONFIGS)}")
    ap.add_argument("--arch", default="two", choices=["two", "single"])
    ap.add_argument("--workers", type=int, default=2, help="processes per traversal (in this process's runs)")
    ap.add_argument("--scheduler", default="",
                    help="run on a dask.distributed cluster: its scheduler file or address (tcp://host:port)")
    ap.add_argument("--no-hard", action="store_true",
                    help="leave out the hard case (the closed sphere) and the ROBUSTNESS cases")
    ap.add_argument("--rtl", default="", metavar="WxH",
                    help="also run frames of every configuration through the RTL at this resolution "
                         "(Verilator; the time columns), on --rtl-scenes")
    ap.add_argument("--rtl-scenes", default="forest,car", help="scenes of scenes/ for the RTL frames")
    ap.add_argument("--rtl-kinds", default="primary,shadow",
                    help="of primary, shadow, steps (the primary rays with every step checked)")
    ap.add_argument("--rtl-jobs", type=int, default=2, help="RTL frames and mappings side by side (local runs)")
    ap.add_argument("--rtl-robust", action="store_true",
                    help="also run every configuration's ROBUSTNESS scene cases through its RTL "
                         "(under a minute each once its build is kept)")
    ap.add_argument("--area", action="store_true",
                    help="also map every configuration's T&I unit (area only; minutes each, kept)")
    ap.add_argument("--lib", default="nangate45", help="the library of --area (synth/libs.py)")
    ap.add_argument("--cached", action="store_true",
                    help="--rtl, --rtl-robust and --area: report what is kept from earlier runs, run none")
    ap.add_argument("--out", default=str(OUT))
    ap.add_argument("--fresh", action="store_true",
                    help="run every job again (the cache in OUT/cache is kept otherwise)")
    a = ap.parse_args(argv)
    try:
        w, h = parse_res(a.res)
    except UsageError as e:
        raise SystemExit(f"accuracy: {e}")
    unknown = [c for c in a.configs.split(",") if c not in CONFIGS]
    if unknown:
        raise SystemExit(f"accuracy: --configs: unknown {', '.join(unknown)} (known: {', '.join(CONFIGS)})")
    if a.workers < 1:
        raise SystemExit(f"accuracy: --workers {a.workers} is not a positive count")
    configs = {c: CONFIGS[c] for c in a.configs.split(",")}
    rtl_res, rtl_scenes, rtl_kinds = None, [], []
    if a.rtl:
        try:
            rtl_res = parse_res(a.rtl)
        except UsageError as e:
            raise SystemExit(f"accuracy: --rtl: {e}")
        rtl_kinds = a.rtl_kinds.split(",")
        bad = [k for k in rtl_kinds if k not in RTL_KINDS]
        if bad or not rtl_kinds:
            raise SystemExit(f"accuracy: --rtl-kinds {a.rtl_kinds!r}: expected some of {', '.join(RTL_KINDS)}")
        rtl_scenes = a.rtl_scenes.split(",")
        missing = [s for s in rtl_scenes if not (ROOT / "scenes" / f"{s}.toml").is_file()]
        if missing:
            raise SystemExit(f"accuracy: --rtl-scenes: {', '.join(missing)}: not a scene of {ROOT / 'scenes'}")
    if a.rtl_jobs < 1:
        raise SystemExit(f"accuracy: --rtl-jobs {a.rtl_jobs} is not a positive count")
    if a.area:
        sys.path.insert(0, str(ROOT / "synth"))
        import libs                                   # synth/libs.py (synth/ is not a package)
        if a.lib not in libs.LIBS:
            raise SystemExit(f"accuracy: --lib {a.lib!r}: expected one of {', '.join(libs.LIBS)}")
    out = Path(a.out)
    names = []
    for s in a.scenes.split(","):
        names += [f"shared:{m}" for m in SHARED_MESHES] if s == "shared" else [s]
    t0 = time.time()
    scenes = []           # every scene read before any run: bad input stops the sweep before its work
    for s in names:
        if s.startswith("shared:"):
            try:
                path = shared_scene_file(s[len("shared:"):], out / "scenes", w, h)
            except SceneError as e:
                raise SystemExit(f"accuracy: scene {s!r}: {e}")
        else:
            path = Path(s) if s.endswith(".toml") else ROOT / "scenes" / f"{s}.toml"
        try:
            scenes.append((path.stem, load_scene(path, w, h)))
        except (OSError, SceneError) as e:
            raise SystemExit(f"accuracy: scene {s!r}: {e}")
    runner = DaskRunner(a.scheduler) if a.scheduler else LocalRunner(a.workers)
    if a.fresh:
        for p in (out / "cache").glob("*.json"):
            p.unlink()
    cache = JobCache(out / "cache")

    def robust_line(r, note=""):
        print(f"robustness {r['config']:<18} " + (f"wrong: {', '.join(r['wrong'])}" if r["wrong"] else
              "all right") + f" ({r['seconds']:.0f} s){note}", flush=True)
    try:
        rows = []
        for stem, spec in scenes:
            rows += run_scene(stem, spec, configs, a.arch, runner, lambda m: print(m, flush=True), cache)
        robust = []
        if not a.no_hard:
            have = {c: cache.get("robustness", c, _num(num)) for c, num in configs.items()}
            for r in (r for r in have.values() if r is not None):
                robust_line(r, " (cached)")

            def done(r):
                cache.put(r, "robustness", r["config"], _num(configs[r["config"]]))
                robust_line(r)
            new = {r["config"]: r for r in runner.map(
                robustness_run, [(c, n) for c, n in configs.items() if have[c] is None], done)}
            robust = [have[c] if have[c] is not None else new[c] for c in configs]
        frames = rtl_frames(rtl_scenes, rtl_res, rtl_kinds, configs, a.arch, runner, cache, a.rtl_jobs,
                            not a.cached) if rtl_res else []
        robust_rtl = rtl_robustness(configs, a.arch, runner, cache, a.rtl_jobs, not a.cached) \
            if a.rtl_robust else []
        areas = area_rows(configs, a.arch, a.lib, runner, a.rtl_jobs, not a.cached) if a.area else []
    finally:
        runner.close()
    rep = {"res": f"{w}x{h}", "arch": a.arch, "seconds": round(time.time() - t0, 1),
           "runner": f"dask {a.scheduler}" if a.scheduler else f"local, {a.workers} processes",
           "reference": Reference.__doc__, "rows": rows, "robustness": robust}
    if rtl_res:
        rep |= {"rtl_res": f"{rtl_res[0]}x{rtl_res[1]}", "rtl": frames}
    if robust_rtl:
        rep["rtl_robustness"] = robust_rtl
    if areas:
        rep["area"] = areas
    out.mkdir(parents=True, exist_ok=True)
    (out / "results.json").write_text(json.dumps(rep, indent=2) + "\n")
    (out / "table.md").write_text(table_md(rep) + "\n")
    (out / "pareto.md").write_text(pareto_md(rep) + "\n")
    pareto_png(rep, out / "pareto.png")
    print(f"accuracy: wrote {out / 'results.json'}, {out / 'table.md'}, {out / 'pareto.md'}, pareto.png "
          f"({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
