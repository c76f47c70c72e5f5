# SPDX-License-Identifier: MIT
"""Whole frames through the RTL, and the T&I unit's area, for the benches and the
accuracy sweep's time and area columns (python -m model.accuracy --rtl RES --area).

* `frame`: one scene's primary or shadow rays through the whole T&I unit under
  Verilator, as make sim sends them (tb/tni/policy.py), every hit (and with trace
  every step) checked against the golden model; bench/rtl_frame.py prints it.
* `rtl_job`: a frame of one numerical configuration (model.geometry.Numerics) at
  the RTL's default depths, in the storage that makes its scene smallest
  (`rtl_storage`), with the model alone timed on the same rays beside it.
* `area_job`: the two-AABB T&I unit of one configuration mapped onto the library
  the quick, area-only way (synth/synth.py, hierarchy kept), and the areas of its
  parts: a box unit, the IST, a TRV, the whole unit; flip-flops and storage bits.

Both are cached by their callers: model/accuracy.py keys a frame by
`source_digest()` (the RTL, the benches and the model), synth/synth.py a mapping
by its run digest.  The frames' kinds are model/accuracy.py's RTL_KINDS.
"""
from __future__ import annotations

import hashlib
import re
import sys
import time
from dataclasses import replace
from pathlib import Path

from model import bvh, layout, render
from model.geometry import BOX_DIRECTED, WATERTIGHT, Numerics
from model.report import CLOCK_MHZ
from model.cli import BVH_CACHE, apply_bvh
from model.scene import SceneError, load_scene, shared_scene_file
from model.traverse import traverse
from tb.tni import policy
from tb.tni.host import RtlConfig
from tb.tni.main import TRI_LIMIT, TRI_LIMIT_REASON, rtl_section

ROOT = Path(__file__).resolve().parents[2]


def scene_path(name: str) -> Path:
    """A scene of scenes/ by name, a scene file's path, or shared:NAME: a mesh of
    ../shared/scenes with the automatic camera and one light (its file written
    under sim_build/scenes)."""
    if name.startswith("shared:"):
        try:
            return shared_scene_file(name[len("shared:"):], ROOT / "sim_build" / "scenes")
        except SceneError as e:
            raise ValueError(f"scene {name!r}: {e}") from None
    return Path(name) if name.endswith(".toml") else ROOT / "scenes" / f"{name}.toml"


def frame(name: str, res, cfg: RtlConfig, trace: bool, tile: int = policy.TILE, progress: bool = True,
          kind: str = "primary", label: str | None = None, model_time: bool = False,
          build: str = "") -> dict:
    """One scene's `kind` rays through the RTL (name: as scene_path takes it):
    primary rays in TxT tiles (tile), or the shadow rays of the
    frame, as make sim sends them (policy.run_kind): the run's figures
    (tb/tni/main.py rtl_section) with the scene's size and the wall times
    (bvh_build_s: the BVH alone; build_s: with the memory image and the sizes).
    label (default: kind) names the run's work directory; model_time: also the
    seconds the model alone takes on the same primary rays and scene (model_s);
    build: --bvh's options over the scene file's [bvh]."""
    path = scene_path(name)
    # a scene too large for the unit is refused before its mesh is generated or loaded
    spec = apply_bvh(load_scene(path, *res, max_triangles=TRI_LIMIT, limit_reason=TRI_LIMIT_REASON), build)
    name = path.stem
    t0 = time.time()
    scene = bvh.build_scene(spec.tris, cfg.fmt, spec.bvh, box_fmt=cfg.box_fmt, cache=BVH_CACHE,
                            storage=cfg.storage, box_quant=cfg.box_quant)
    tb = time.time()
    img = bvh.memory_image(scene)
    cfg = policy.frame_sizes(cfg, spec, scene, img)
    t1 = time.time()
    # one work directory per configuration: runs of different builds may go in parallel
    tag = hashlib.sha1(cfg.build_id().encode()).hexdigest()[:8]
    tag += "" if not build else "-" + hashlib.sha1(repr(spec.bvh).encode()).hexdigest()[:6]
    work = ROOT / "sim_build" / "bench" / f"rtl-{name}-{label or kind}-{tag}"
    if kind == "primary":
        rays, _, _ = render.camera_rays(spec, cfg.fmt, cfg.box_fmt)
        _, runs = policy.run_batch(scene, rays, cfg, work, image=img, trace=trace, progress=progress,
                                   label="primary",
                                   order=policy.send_order("primary", len(rays), spec, None, tile, cfg.fronts))
    else:
        runs = policy.run_kind(spec, scene, cfg, work, kind, image=img, trace=trace, progress=progress)
    t2 = time.time()
    if model_time and kind == "primary":
        traverse(cfg.arch, scene, rays, cfg.numerics(), cfg.stack_depth, workers=1)
    t3 = time.time()
    sec = rtl_section({kind: runs}, cfg, CLOCK_MHZ)["total"]
    # a run that matched the model needs its files no more (a frame's memory image, rays
    # and hits: 200 MB at 1280x720, one work directory per build); a mismatch (a wrong
    # hit or step, a break of the valid/ready rule) keeps them
    if sec["mismatches"] == 0:
        for f in work.glob("*.bin"):
            f.unlink()
    sec.update({"scene": name, "kind": kind, "triangles": int(len(spec.tris)),
                "bvh": spec.bvh.describe(), "references": int(len(scene.tris)),
                "zero_area_dropped": scene.dropped,
                "storage": cfg.storage, "scene_bytes": bvh.scene_bytes(scene, cfg.arch),
                "resolution": f"{spec.width}x{spec.height}", "build_s": t1 - t0, "bvh_build_s": tb - t0,
                "rtl_run_s": t2 - t1})
    if model_time and kind == "primary":
        sec["model_s"] = t3 - t2
    return sec


def rtl_storage(num: Numerics, arch: str) -> str:
    """The storage an RTL frame of `num` runs in: quantized where its boxes are,
    otherwise packed where that makes a node or a triangle smaller, otherwise full."""
    if num.box_quant:
        return "quantized"
    node = layout.node_record("full") if arch == "two" else layout.CLASSIC_NODE
    smaller = any(layout.record_bytes(rec, "packed", fw) < layout.record_bytes(rec, "full", fw)
                  for rec, fw in ((node, num.bfmt.width), (layout.TRIANGLE, num.fmt.width)))
    return "packed" if smaller else "full"


def rtl_config(num: Numerics, arch: str) -> RtlConfig:
    """The bench's default build (tb/tni/host.py RtlConfig: depths, L1s, slots)
    at `num`'s numerics, in rtl_storage(num)."""
    cfg = RtlConfig(arch=arch, fmt=num.fmt, box_fmt=num.bfmt, tri_test=num.tri_test,
                    box_rounding=num.box_rounding, box_ulps=num.box_ulps,
                    storage=rtl_storage(num, arch), box_quant=num.box_quant)
    cfg.check()
    return cfg


# the model's modules a frame never runs: the sweep's reports, the ROBUSTNESS cases
# and the FP64 reference (tb/tni/test_sweep.py checks a frame imports none of them)
NOT_IN_FRAMES = ("accuracy.py", "robustness.py", "reference.py")


def frame_sources() -> list[Path]:
    """The files a frame's figures depend on (source_digest): the RTL, the bench's
    Verilog (its DRAM model among it) and Python, the model."""
    return sorted((ROOT / "rtl").rglob("*.v")) + sorted((ROOT / "rtl").rglob("*.vh")) \
        + sorted((ROOT / "tb" / "hdl").glob("*.v")) \
        + [p for d in ("tb/common", "tb/tni") for p in sorted((ROOT / d).glob("*.py"))
           if not p.name.startswith(("test_", "conftest")) and p != Path(__file__)] \
        + [p for p in sorted((ROOT / "model").glob("*.py")) if p.name not in NOT_IN_FRAMES]


def source_digest() -> str:
    """What an RTL frame's figures depend on besides its arguments: the RTL and its
    includes, the bench's code (not its tests; its Verilog too), the golden model's (not the modules
    of NOT_IN_FRAMES), and of this module the functions that make a frame, not its
    printing, its area side or its ROBUSTNESS side."""
    import inspect
    h = hashlib.sha1()
    files = frame_sources()
    for f in files:
        h.update(str(f.relative_to(ROOT)).encode())
        h.update(f.read_bytes())
    for fn in (frame, rtl_storage, rtl_config):
        h.update(inspect.getsource(fn).encode())
    return h.hexdigest()[:16]


def rtl_job(name: str, res, cname: str, num: Numerics, arch: str, kind: str, progress: bool = False) -> dict:
    """One frame of the sweep: `kind` (primary, shadow or steps) on scene `name` at
    `num` through the RTL (hits checked; steps: every step as well), and for primary
    rays the model alone on the same rays, both timed; progress: the simulation's
    progress on stderr."""
    cfg = rtl_config(num, arch)
    if progress:
        print(f"  rtl {name} {cname} {kind}: {res[0]}x{res[1]}, {cfg.storage} storage", file=sys.stderr, flush=True)
    sec = frame(name, res, cfg, trace=kind == "steps", progress=progress,
                kind="shadow" if kind == "shadow" else "primary", label=kind, model_time=kind == "primary")
    sec["first_mismatches"] = sec["first_mismatches"][:5]
    return {**sec, "scene": name, "config": cname, "kind": kind, "storage": cfg.storage,
            "box_stages": cfg.box_stages, "ist_stages": cfg.ist_stages}


# ------------------------------------------------------------------ ROBUSTNESS

class RtlTrace:
    """model/robustness.py's tracer through the RTL: each call one batch of rays
    through the T&I unit of `num` (rtl_config: the build its frames run on), every
    hit and step checked against the model.  runs: the RtlRuns, in call order."""

    def __init__(self, work: Path):
        self.work, self.runs = work, []

    def __call__(self, arch: str, scene: bvh.Scene, rays, num: Numerics):
        cfg = rtl_config(num, arch)
        if scene.storage != cfg.storage:        # the layout alone: it changes no value
            bvh.check_packed(scene.two, len(scene.tris), int(scene.prim_id.max(initial=0)))
            scene = replace(scene, storage=cfg.storage)
        res, runs = policy.run_batch(scene, rays, cfg, self.work, image=bvh.memory_image(scene),
                                     label=f"{arch}{len(self.runs)}", trace=True)
        self.runs += runs
        return res


def robust_job(cname: str, num: Numerics, arch: str) -> dict:
    """ROBUSTNESS.md's scene cases (model/robustness.py SCENE_CASES) of one
    configuration through its RTL (architecture `arch`, the sweep's): what each
    case measures there, and the runs' rays and mismatches (hits, steps, the
    valid/ready rule; a ray not answered exactly once is a hit mismatch)."""
    from model import robustness
    t0 = time.time()
    tag = hashlib.sha1(repr((cname, arch)).encode()).hexdigest()[:8]
    tr = RtlTrace(ROOT / "sim_build" / "bench" / f"robust-{tag}")
    cases = robustness.run(num, trace=tr, archs=(arch,))
    return {"config": cname, "arch": arch, "cases": cases, "wrong": robustness.wrong_cases(cases),
            "runs": len(tr.runs), "rays": sum(r.rays for r in tr.runs),
            "mismatches": sum(r.mismatches for r in tr.runs),   # hits, steps, valid/ready rule
            "first_mismatches": [m for r in tr.runs for m in r.first_mismatches][:5],
            "storage": rtl_storage(num, arch), "seconds": time.time() - t0}


def robust_digest() -> str:
    """What a robust_job's result depends on besides the frames' sources
    (source_digest): the cases, and this module's code that runs them."""
    import inspect
    h = hashlib.sha1((ROOT / "model" / "robustness.py").read_bytes())
    for fn in (RtlTrace, robust_job):
        h.update(inspect.getsource(fn).encode())
    return h.hexdigest()[:16]


# ------------------------------------------------------------------ area

TOP_UNIT = {"two": "tni_top_two", "single": "tni_top_single"}
# the parts of the T&I unit the sweep reports, per architecture: name -> the module (its base name)
PARTS = {arch: {"box unit": box, "IST": "tni_ist", "TRV": "tni_trv"}
         for arch, box in (("two", "tni_ray_aabb2"), ("single", "tni_ray_aabb1"))}


def top_params(num: Numerics, arch: str) -> tuple[tuple[int, int], dict]:
    """The T&I unit's format and the parameters of `num` (and its storage) that
    differ from tni_top's defaults, for synth/synth.py."""
    cfg = rtl_config(num, arch)
    p = {}
    bf = num.bfmt
    if bf != num.fmt:
        p |= {"BOX_EXP_W": bf.exp_w, "BOX_MAN_W": bf.man_w}
    base = Numerics()
    for k, v, v0 in (("TRI_TEST", num.tri_test == WATERTIGHT, base.tri_test == WATERTIGHT),
                     ("DIRECTED", num.box_rounding == BOX_DIRECTED, base.box_rounding == BOX_DIRECTED),
                     ("BOX_ULPS", num.box_ulps, base.box_ulps)):
        if v != v0:
            p[k] = int(v)
    if cfg.storage != "full":
        p["PACKED"] = 1
    if cfg.box_quant:
        p["QUANT"] = cfg.box_quant
    return (num.fmt.exp_w, num.fmt.man_w), p


def synth_flow():
    """synth/synth.py, the mapping flow (synth/ is not a package)."""
    if str(ROOT / "synth") not in sys.path:
        sys.path.insert(0, str(ROOT / "synth"))
    import synth
    return synth


def inclusive_totals(stat: str, own_value) -> dict[str, float]:
    """yosys `stat` of a hierarchical design: for each module (by its full name)
    own_value(body) of its own section, plus that of every module it instantiates,
    times their instances, all the way down (the total of one instance)."""
    own, kids = {}, {}
    for m in re.finditer(r"^=== (\S+) ===$(.*?)(?=^=== |\Z)", stat, re.M | re.S):
        name, body = m.group(1), m.group(2)
        if name == "design":
            continue
        own[name] = own_value(body)
        kids[name] = cell_counts(body)

    def total(name, seen=()):
        return own[name] + sum(n * total(c, seen + (name,)) for c, n in kids[name] if c in own and c not in seen)
    return {name: total(name) for name in own}


def cell_counts(body: str) -> list[tuple[str, int]]:
    """(cell type, count) of a module's section of yosys `stat`: its library cells
    and the modules it instantiates."""
    return [(c, int(n)) for c, n in re.findall(r"^\s+(\S+)\s+(\d+)$", body, re.M)]


def own_area(body: str) -> float:
    """A module's own cells' area in its `stat -liberty` section (0 for none)."""
    a = re.search(r"Chip area for module '\\?(\S+?)':\s+([\d.]+)", body)
    return float(a.group(2)) if a else 0.0


def inclusive_areas(stat: str) -> dict[str, float]:
    """inclusive_totals of the modules' areas by base name (a $paramod's name after
    its backslash); the first module of a base name where there are several."""
    out: dict[str, float] = {}
    for name, a in inclusive_totals(stat, own_area).items():
        out.setdefault(synth_flow().module_base(name), a)
    return out


def area_job(cname: str, num: Numerics, arch: str, lib: str, run: bool = True) -> dict | None:
    """The T&I unit of `num` mapped the quick, area-only way (hierarchy kept;
    synth.synth_cached), in the storage of its frames: its area and its parts'
    (PARTS), um2.  run False: only a mapping kept from an earlier run (None if
    there is none)."""
    synth = synth_flow()
    fmt, params = top_params(num, arch)
    unit = TOP_UNIT[arch]
    if not run:
        kept = synth.OUT / "runs" / f"{unit}-{synth.run_digest(unit, fmt, None, False, lib, CLOCK_MHZ, False, params)}.json"
        if not kept.is_file():
            return None
    r = synth.synth_cached(unit, fmt, None, False, lib, CLOCK_MHZ, False, params)
    tag = Path(r["netlist"]).name.removesuffix(".netlist.v")
    parts = inclusive_areas((synth.OUT / f"{tag}.stat.txt").read_text())
    return {"config": cname, "unit": unit, "format": r["format"], "box_format": num.bfmt.name,
            "storage": rtl_storage(num, arch) + (f" k={num.box_quant}" if num.box_quant else ""),
            "params": params, "lib": lib,
            "flow": "area only: hierarchy kept, yosys's quick mapping (abc -fast)",
            "area_um2": r["area_um2"], "logic_um2": r["logic_um2"], "flip_flops": r["flip_flops"],
            "storage_bits": r["storage_bits"], "storage_sram_um2": r["storage_sram_um2"],
            "parts_um2": {k: round(parts.get(m, 0.0), 1) for k, m in PARTS[arch].items()},
            "measured": r.get("measured"), "seconds": r["seconds"], "reused": r["reused"]}
