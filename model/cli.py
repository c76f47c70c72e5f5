# SPDX-License-Identifier: MIT
"""`python -m model ...`: the entry points the Makefile calls."""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

from . import buses, bvh, layout, render, report
from .fp import Format
from .geometry import BOX_DIRECTED, BOX_RNE, MT, WATERTIGHT, Numerics
from .scene import SceneError, load_scene
from .traverse import ARCHS, traverse

DEFAULT_SCENE = Path(__file__).resolve().parent.parent / "scenes" / "default.toml"
BVH_CACHE = Path(__file__).resolve().parent.parent / "sim_build" / "bvh"   # builds with spatial splits


class UsageError(Exception):
    pass


# --tri-test: the names the docs use and the short ones
TRI_TESTS = {"mt": MT, "moller-trumbore": MT, "wt": WATERTIGHT, "watertight": WATERTIGHT}


def tri_test(text: str) -> str:
    try:
        return TRI_TESTS[text.lower()]
    except KeyError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected one of {', '.join(TRI_TESTS)}") from None


class Parser(argparse.ArgumentParser):
    """Bad arguments: one error line and exit status 2, as for every other bad input."""

    def error(self, message):
        print(f"error: {self.prog}: {message}", file=sys.stderr)
        sys.exit(2)


def parse_res(text: str | None):
    if not text:
        return None, None
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise UsageError(f"RES={text!r}: expected WIDTHxHEIGHT, e.g. 256x144") from None
    if w < 1 or h < 1:
        raise UsageError(f"RES={text!r}: width and height must be >= 1")
    return w, h


def parse_formats(fmt_text: str, box_text: str | None):
    """FORMAT and BOX_FORMAT -> (triangle Format, box Format or None when the same)."""
    out = []
    for name, text in (("FORMAT", fmt_text), ("BOX_FORMAT", box_text)):
        try:
            out.append(Format.parse(text) if text else None)
        except ValueError as e:
            raise UsageError(f"{name}={text!r}: {e}") from None
    fmt, box = out
    return fmt, None if box == fmt else box


DEFAULT_BOX_QUANT = 8


def parse_storage(storage: str, box_quant: int | None) -> int:
    """STORAGE and BOX_QUANT -> the child boxes' count bits (0 unless quantized;
    DEFAULT_BOX_QUANT when quantized and not given)."""
    if storage != "quantized":
        if box_quant:
            raise UsageError(f"BOX_QUANT={box_quant}: quantized counts need STORAGE=quantized "
                             f"(STORAGE={storage})")
        return 0
    return DEFAULT_BOX_QUANT if box_quant is None else box_quant


def add_format_args(ap):
    """--format and --box-format, as make sim, make model-sim and bench/rtl_frame.py
    take them (parse_formats reads them)."""
    ap.add_argument("--format", default="8/23",
                    help="EXP_W/MAN_W: the triangle format, and the box format unless --box-format")
    ap.add_argument("--box-format", default=None,
                    help="EXP_W/MAN_W of node boxes and the ray-AABB tests (default: --format)")


def add_storage_args(ap):
    """--storage and --box-quant, as make sim and make model-sim pass them."""
    ap.add_argument("--storage", default="full", choices=layout.STORAGES,
                    help="nodes and triangles: a 32-bit word per field (full), each field at "
                         "its format's width (packed), or packed with the two-BVH's child boxes "
                         "as k-bit counts (quantized); docs/layout.md")
    ap.add_argument("--box-quant", type=int, default=None, metavar="K",
                    help=f"storage quantized: the counts' bits (default {DEFAULT_BOX_QUANT})")


def add_bvh_arg(ap):
    """--bvh, as make sim and make model-sim pass BVH=..."""
    ap.add_argument("--bvh", default="", metavar="KEY=VAL,...",
                    help="override the scene file's [bvh]: leaf_size=N, pass_cost=X|none, "
                         "spatial=X (extra references for spatial splits, x triangles), "
                         "drop_degenerate=0|1 (docs/bvh.md)")


def apply_bvh(spec, text: str):
    """spec with its [bvh] options overridden by --bvh text (UsageError if bad)."""
    if not text:
        return spec
    try:
        spec.bvh = bvh.parse_build(text, spec.bvh)
    except ValueError as e:
        raise UsageError(f"BVH={text!r}: {e}") from None
    return spec


def _progress_tracer(scene, num, arch, stack_depth, quiet, workers):
    from tqdm import tqdm

    def tracer(rays, kind):
        bar = tqdm(total=len(rays), desc=f"{kind:>10} rays", unit="ray", unit_scale=True,
                   disable=quiet, leave=False, file=sys.stderr, mininterval=0.5)
        last = [0]

        def prog(done):
            bar.update(done - last[0])
            last[0] = done

        res = traverse(arch, scene, rays, num, stack_depth, progress=prog, workers=workers)
        bar.close()
        return res

    return tracer


def run_sim(args) -> dict:
    t0 = time.time()
    w, h = parse_res(args.res)
    spec = apply_bvh(load_scene(args.scene, w, h), args.bvh)
    try:
        fmt, box_fmt = parse_formats(args.format, args.box_format)
        num = Numerics(fmt, args.box_rounding, args.tri_test, box_fmt=box_fmt,
                       box_quant=parse_storage(args.storage, args.box_quant))
    except ValueError as e:
        raise UsageError(str(e)) from None
    if args.stack_depth < 1:
        raise UsageError(f"STACK_DEPTH={args.stack_depth}: must be >= 1")
    if num.box_quant and args.arch != "two":
        raise UsageError("STORAGE=quantized: quantized nodes are two-BVH nodes (ARCH=two)")
    t1 = time.time()
    try:
        scene = bvh.scene_for(spec.tris, num, spec.bvh, storage=args.storage, cache=BVH_CACHE)
    except ValueError as e:
        raise UsageError(f"{spec.name}: {e}") from None
    t2 = time.time()
    tracer = _progress_tracer(scene, num, args.arch, args.stack_depth, args.quiet, args.workers)
    frame = render.render(spec, fmt, tracer, num.box_fmt)
    t3 = time.time()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    render.write_png(out / "image.png", frame.image)
    pr = frame.primary
    np.savez_compressed(out / "hits.npz", origin=frame.primary_rays.org,
                        direction=frame.primary_rays.dir, prim_id=pr.prim, t=pr.t, u=pr.u, v=pr.v)
    cfg = report.UnitConfig(n_trv=args.n_trv, n_ist=args.n_ist)
    rep = report.build_report(
        scene=spec.name, arch=args.arch, resolution=f"{spec.width}x{spec.height}", frame=frame,
        cfg=cfg, params={"format": fmt.name, "box_format": num.bfmt.name, "stack_depth": args.stack_depth,
                         "box_rounding": num.box_rounding, "tri_test": num.tri_test,
                         "leaf_size": spec.leaf_size, "bvh": spec.bvh.describe(), "triangles": int(len(spec.tris)),
                         "references": int(len(scene.tris)), "zero_area_dropped": scene.dropped,
                         "two_bvh_nodes": scene.two.n, "classic_nodes": scene.classic.n,
                         "storage": scene.storage, "box_quant": scene.box_quant,
                         "scene_bytes": bvh.scene_bytes(scene, args.arch)},
        wall_s={"load": t1 - t0, "build": t2 - t1, "trace": t3 - t2, "total": time.time() - t0})
    report.write_report(out / "report.json", rep)
    if not args.quiet:
        print(report.summary(rep))
        print(f"wrote {out / 'report.json'}, {out / 'image.png'}, {out / 'hits.npz'}")
    return rep


def main(argv=None) -> int:
    ap = Parser(prog="python -m model")
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sim", help="render a scene through the golden model")
    s.add_argument("--scene", default=str(DEFAULT_SCENE))
    s.add_argument("--res", default=None, help="WIDTHxHEIGHT (default: the scene's)")
    s.add_argument("--out", default="sim_build/sim")
    s.add_argument("--arch", default="two", choices=sorted(ARCHS))
    add_format_args(s)
    add_storage_args(s)
    add_bvh_arg(s)
    s.add_argument("--stack-depth", type=int, default=8)
    s.add_argument("--box-rounding", default=BOX_DIRECTED, choices=[BOX_DIRECTED, BOX_RNE])
    s.add_argument("--tri-test", default=MT, type=tri_test, metavar="{mt,wt,watertight}",
                   help="triangle test: Moller-Trumbore (mt) or watertight (wt)")
    s.add_argument("--n-trv", type=int, default=4)
    s.add_argument("--n-ist", type=int, default=1)
    s.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="processes for the model (default: all cores)")
    s.add_argument("--quiet", action="store_true")
    sub.add_parser("layout", help="write rtl/include/tni_layout.vh, tni_bus*.vh and docs/layout.md "
                                  "from model/layout.py and model/buses.py")
    args = ap.parse_args(argv)
    try:
        if args.cmd == "sim":
            run_sim(args)
        elif args.cmd == "layout":
            print(f"wrote {layout.write_verilog_header()}")
            for p in buses.write_verilog_headers():
                print(f"wrote {p}")
            print(f"wrote {layout.write_docs()}")
    except (SceneError, UsageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0
