"""Host side of an RTL run: memory image and rays in, hits and step traces out,
and the scoreboard against the golden model.

`run_rays` is one simulation: it writes the model's memory image and a ray batch
as hex files, runs tb/hdl/tb_tni.v under cocotb (tb/tni/frame.py), reads back
every hit and every step-trace record the RTL wrote, and compares them with the
model: each hit field bit for bit, and each ray's steps in order, naming the ray,
step, cycle, expected and actual record of the first difference.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from model import bvh, fp
from model.bvh import Scene
from model.fp import Format
from model.geometry import BOX_DIRECTED, MT, WATERTIGHT, Numerics
from model.layout import NULL
from model.rays import Rays, encode_rays
from model.traverse import KIND_NAMES, Result, traverse
from tb.common import sim

ROOT = Path(__file__).resolve().parents[2]
LINE_BYTES = 64
ARCH_PARAM = {"two": 0, "single": 1}     # tni_top's ARCH


@dataclass
class RtlConfig:
    """Parameters of the RTL build and of the bench around it (DESIGN section 6)."""

    arch: str = "two"            # two: two-AABB TRV; single: the single-pipeline baseline
    fmt: Format = field(default_factory=lambda: Format(8, 23))
    n_trv: int = 4
    n_ist: int = 1
    stack_depth: int = 8
    slots: int = 128             # rays in flight per TRV
    tri_test: str = MT
    box_rounding: str = BOX_DIRECTED
    box_ulps: int = 2
    l1t_sets: int = 64
    l1t_ways: int = 4
    l1i_sets: int = 128
    l1i_ways: int = 4
    line_recs: int = 1
    l1_pend: int = 128           # requests in flight per L1
    l1_mshr: int = 32            # outstanding misses per L1
    stall_seed: int = 0          # != 0: random stalls on the unit's internal FIFOs
    mem_words_log2: int = 23     # DRAM model size (32 MiB)
    max_rays_log2: int = 20      # ray source capacity per run
    sim: str = "verilator"
    # bench, per run (no rebuild)
    dram_lat: int = 50           # cycles (100 ns at 500 MHz)
    dram_bytes_per_cycle: int = 16
    dram_jit: int = 0
    src_stall_pct: int = 0
    sink_stall_pct: int = 0
    seed: int = 1

    def parameters(self) -> dict:
        return {"ARCH": ARCH_PARAM[self.arch], "EXP_W": self.fmt.exp_w, "MAN_W": self.fmt.man_w, "N_TRV": self.n_trv,
                "N_IST": self.n_ist, "STACK_DEPTH": self.stack_depth, "SLOTS": self.slots,
                "TRI_TEST": int(self.tri_test == WATERTIGHT),
                "DIRECTED": int(self.box_rounding == BOX_DIRECTED), "BOX_ULPS": self.box_ulps,
                "L1T_SETS": self.l1t_sets, "L1T_WAYS": self.l1t_ways, "L1I_SETS": self.l1i_sets,
                "L1I_WAYS": self.l1i_ways, "LINE_RECS": self.line_recs,
                "L1_PEND": self.l1_pend, "L1_MSHR": self.l1_mshr,
                "STALL_SEED": self.stall_seed, "MEM_WORDS": 1 << self.mem_words_log2,
                "MAX_RAYS": 1 << self.max_rays_log2}

    def build_id(self) -> str:
        """Readable and unique: the main parameters, then a hash of all of them."""
        p = self.parameters()
        digest = hashlib.sha1(repr(sorted(p.items())).encode()).hexdigest()[:10]
        return (f"tni-{self.arch}-{self.fmt.exp_w}-{self.fmt.man_w}-t{self.n_trv}-i{self.n_ist}-"
                f"d{self.stack_depth}-s{self.slots}{'-stall' if self.stall_seed else ''}-{digest}")

    def numerics(self) -> Numerics:
        return Numerics(self.fmt, self.box_rounding, self.tri_test, box_ulps=self.box_ulps)

    def check(self):
        def pow2(name, v):
            if v < 1 or v & (v - 1):
                raise ValueError(f"{name}={v}: must be a power of two >= 1")
        if self.arch not in ARCH_PARAM:
            raise ValueError(f"ARCH={self.arch!r}: expected one of {', '.join(ARCH_PARAM)}")
        if not 1 <= self.n_trv <= 16:
            raise ValueError(f"N_TRV={self.n_trv}: must be 1..16")
        if not 1 <= self.n_ist <= 8:
            raise ValueError(f"N_IST={self.n_ist}: must be 1..8")
        if not 1 <= self.stack_depth <= 64:
            raise ValueError(f"STACK_DEPTH={self.stack_depth}: must be 1..64")
        for n in ("slots", "l1t_sets", "l1i_sets", "line_recs", "l1_pend", "l1_mshr"):
            pow2(n.upper(), getattr(self, n))
        if self.slots < 2:
            raise ValueError(f"SLOTS={self.slots}: must be >= 2")
        if self.sim not in ("verilator", "icarus"):
            raise ValueError(f"SIM={self.sim!r}: expected verilator or icarus")
        if (LINE_BYTES * self.line_recs) % self.dram_bytes_per_cycle:
            raise ValueError(f"dram_bytes_per_cycle={self.dram_bytes_per_cycle}: must divide "
                             f"the {LINE_BYTES * self.line_recs}-byte line")


# ------------------------------------------------------------- hex files

_HEX = np.frombuffer(b"0123456789abcdef", dtype=np.uint8)


def write_hex_words(path: Path, words: np.ndarray):
    """One 32-bit word per line, 8 hex digits: what $readmemh reads, written fast."""
    b = np.ascontiguousarray(words, dtype=np.uint32).astype(">u4").view(np.uint8).reshape(-1, 4)
    out = np.empty((len(b), 9), dtype=np.uint8)
    out[:, 0:8:2] = _HEX[b >> 4]
    out[:, 1:8:2] = _HEX[b & 15]
    out[:, 8] = ord("\n")
    out.tofile(path)


def _hexval(cols: np.ndarray) -> np.ndarray:
    """(n, k) ASCII hex digits -> (n,) uint64."""
    c = cols.astype(np.int64)
    d = np.where(c >= ord("a"), c - ord("a") + 10, c - ord("0"))
    if (d < 0).any() or (d > 15).any():
        raise ValueError("not a hex field (x or z in the RTL output?)")
    w = 16 ** np.arange(cols.shape[1] - 1, -1, -1, dtype=np.int64)
    return (d * w).sum(axis=1).astype(np.uint64)


def read_records(path: Path, ncols: int) -> np.ndarray:
    """Lines of fixed-width hex fields after the last '# start' marker -> (n, ncols) uint64."""
    raw = np.fromfile(path, dtype=np.uint8)
    marker = raw.tobytes().rfind(b"# start\n")
    if marker < 0:
        raise ValueError(f"{path}: no '# start' marker: the run did not start")
    raw = raw[marker + 8:]
    if len(raw) == 0:
        return np.zeros((0, ncols), dtype=np.uint64)
    nl = np.nonzero(raw == ord("\n"))[0]
    width = int(nl[0]) + 1
    if len(raw) % width or not (raw[width - 1::width] == ord("\n")).all():
        raise ValueError(f"{path}: records are not all {width} bytes")
    rec = raw.reshape(-1, width)[:, :-1]
    spaces = np.nonzero(rec[0] == ord(" "))[0]
    bounds = np.concatenate([[-1], spaces, [width - 1]])
    if len(bounds) - 1 != ncols:
        raise ValueError(f"{path}: expected {ncols} fields per record, found {len(bounds) - 1}")
    return np.stack([_hexval(rec[:, bounds[i] + 1:bounds[i + 1]]) for i in range(ncols)], axis=1)


# ------------------------------------------------------------- ray order

def tile_order(width: int, height: int, tile: int = 8) -> np.ndarray:
    """Pixel indices (row-major) in the order a ray generator walks the screen:
    tile x tile blocks, the blocks in Morton (Z) order, scanline order inside a
    block.  Neighbouring rays then share BVH nodes and triangles in the L1s."""
    y, x = np.divmod(np.arange(width * height), width)
    bx, by = x // tile, y // tile

    def spread(v):
        v = v.astype(np.uint64)
        out = np.zeros_like(v)
        for b in range(16):
            out |= ((v >> np.uint64(b)) & np.uint64(1)) << np.uint64(2 * b)
        return out
    key = (spread(bx) | (spread(by) << np.uint64(1))) * np.uint64(tile * tile) + \
        ((y % tile) * tile + (x % tile)).astype(np.uint64)
    return np.argsort(key, kind="stable")


def shadow_order(pixel_order: np.ndarray, primary_hit: np.ndarray, n_lights: int) -> np.ndarray:
    """Order of the shadow rays as the shader of each primary hit would emit them:
    hit by hit in the primary rays' order, one ray per light.  model/render.py
    lists them light by light, each light's in pixel order of the hits."""
    hit = np.nonzero(primary_hit)[0]
    rank = np.empty(len(pixel_order), dtype=np.int64)
    rank[pixel_order] = np.arange(len(pixel_order))
    j = np.arange(len(hit) * n_lights)
    return np.lexsort((j // len(hit), rank[hit[j % len(hit)]]))


# ------------------------------------------------------------- one run

TRACE_FIELDS = ("kind", "node", "hits", "action", "next", "npop")


@dataclass
class RtlRun:
    result: Result                   # the RTL's hits, the RTL's counters
    model: Result                    # the golden model's
    rays: int
    cycles: int                      # first ray accepted .. last hit out
    counters: dict
    dram_bytes: int
    wall_s: float
    sim_s: float
    hit_mismatches: int
    trace_mismatches: int
    trace_checked: bool
    first_mismatches: list = field(default_factory=list)
    resets: int = 0

    @property
    def mismatches(self) -> int:
        return self.hit_mismatches + self.trace_mismatches

    def mrps(self, clock_mhz: float = 500.0) -> float:
        return self.rays / (self.cycles / clock_mhz) if self.cycles else 0.0

    def summary(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if k not in ("result", "model")}
        d["mrps_500mhz"] = self.mrps()
        d["cycles_per_wall_s"] = self.cycles / self.sim_s if self.sim_s else None
        return d


def _fmt_step(r) -> str:
    kind = KIND_NAMES.get(int(r[0]), str(r[0]))
    nx = "-" if int(r[4]) in (NULL, -1) else int(r[4])
    return f"{kind} node {int(r[1])} hits {int(r[2])} action {int(r[3]):#04x} next {nx} npop {int(r[5])}"


def compare(model: Result, hits: np.ndarray, trace: np.ndarray | None, fmt: Format, n: int,
            limit: int = 10):
    """Scoreboard.  hits: (n, 6) [id, hit, prim, t, u, v] bits; trace: (m, 8) records
    [ray, kind, node, hits, action, next, npop, cycle] in the RTL's output order."""
    msgs = []
    ids = hits[:, 0].astype(np.int64)
    if (ids < 0).any() or (ids >= n).any():
        raise AssertionError(f"RTL answered ray ids outside 0..{n - 1}")
    seen = np.bincount(ids, minlength=n)
    dup, lost = np.nonzero(seen > 1)[0], np.nonzero(seen == 0)[0]
    if len(dup) or len(lost):
        msgs.append(f"every ray must come out exactly once: {len(dup)} answered more than once "
                    f"(first {dup[:5].tolist()}), {len(lost)} never (first {lost[:5].tolist()})")
    # one answer per ray: the first (a missing ray counts as a miss of every field)
    first = np.full(n, -1, dtype=np.int64)
    first[ids[::-1]] = np.arange(len(ids))[::-1]
    h = np.zeros((n, hits.shape[1]), dtype=np.uint64)
    h[first >= 0] = hits[first[first >= 0]]
    h[first < 0, 1:] = np.uint64(0xDEADBEEF)
    want = np.stack([model.hit.astype(np.uint64),
                     np.where(model.hit, model.prim, NULL).astype(np.int64).astype(np.uint64),
                     fp.encode(model.t, fmt).astype(np.uint64),
                     fp.encode(model.u, fmt).astype(np.uint64),
                     fp.encode(model.v, fmt).astype(np.uint64)], axis=1)
    got = h[:, 1:6]
    bad = np.nonzero((want != got).any(axis=1) | (seen != 1))[0]
    for r in bad[:limit]:
        msgs.append(f"hit of ray {r}: expected [hit prim t u v] = {[hex(int(x)) for x in want[r]]} "
                    f"got {[hex(int(x)) for x in got[r]]}")
    tbad = 0
    if trace is not None:
        mt = model.trace
        exp = np.stack([mt["kind"].astype(np.int64), mt["node"].astype(np.int64) & 0xFFFFFFFF,
                        mt["hits"].astype(np.int64), mt["action"].astype(np.int64),
                        mt["next"].astype(np.int64) & 0xFFFFFFFF, mt["npop"].astype(np.int64)],
                       axis=1)
        tr = trace.astype(np.int64)
        order = np.lexsort((np.arange(len(tr)), tr[:, 7], tr[:, 0]))   # by ray, cycle, output order
        tr = tr[order]
        ecount = np.bincount(mt["ray"], minlength=n)
        gcount = np.bincount(tr[:, 0], minlength=n) if len(tr) else np.zeros(n, np.int64)
        if len(gcount) > n:
            raise AssertionError(f"RTL traced ray {len(gcount) - 1}, only {n} were sent")
        eoff = np.concatenate([[0], np.cumsum(ecount)])
        goff = np.concatenate([[0], np.cumsum(gcount)])
        same_len = ecount == gcount
        # rays with the same number of steps: compare record by record, vectorised
        rays_eq = np.nonzero(same_len)[0]
        sel_e = np.repeat(eoff[:-1][rays_eq], ecount[rays_eq]) + (
            np.arange(ecount[rays_eq].sum()) - np.repeat(np.cumsum(ecount[rays_eq]) - ecount[rays_eq],
                                                        ecount[rays_eq]))
        sel_g = sel_e - eoff[:-1][mt["ray"][sel_e]] + goff[:-1][mt["ray"][sel_e]]
        diff = (exp[sel_e] != tr[sel_g, 1:7]).any(axis=1)
        bad_rays = set(np.unique(mt["ray"][sel_e][diff]).tolist()) | set(np.nonzero(~same_len)[0].tolist())
        tbad = len(bad_rays)
        for r in sorted(bad_rays)[:limit]:
            e = exp[eoff[r]:eoff[r + 1]]
            g = tr[goff[r]:goff[r + 1]]
            k = next((i for i in range(min(len(e), len(g))) if (e[i] != g[i, 1:7]).any()),
                     min(len(e), len(g)))
            cyc = int(g[k, 7]) if k < len(g) else (int(g[-1, 7]) if len(g) else -1)
            msgs.append(f"ray {r} step {k} cycle {cyc}: expected "
                        f"{_fmt_step(e[k]) if k < len(e) else 'no step'}, got "
                        f"{_fmt_step(g[k, 1:7]) if k < len(g) else 'no step'} "
                        f"({len(e)} steps expected, {len(g)} traced)")
    return len(bad), tbad, msgs


def run_rays(scene: Scene, rays: Rays, cfg: RtlConfig, work: Path, *, image=None,
             trace: bool = True, reset_at: int | None = None, progress: bool = False,
             model: Result | None = None, label: str = "rays",
             order: np.ndarray | None = None) -> RtlRun:
    """Simulate one batch of rays through the RTL and score it against the model.

    order: the sequence in which the ray source sends the rays (a permutation;
    default: as given).  Ray ids stay the indices into ``rays``."""
    cfg.check()
    n = len(rays)
    if n == 0:
        raise ValueError("no rays to simulate")
    if n > 1 << cfg.max_rays_log2:
        raise ValueError(f"{n} rays: the bench holds at most {1 << cfg.max_rays_log2} per run")
    t0 = time.time()
    work = Path(work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    img = image if image is not None else bvh.memory_image(scene)
    if len(img.words) > 1 << cfg.mem_words_log2:
        raise ValueError(f"memory image of {len(img.words)} words does not fit the bench's "
                         f"{1 << cfg.mem_words_log2}-word DRAM model")
    mem_path, ray_path = work / "mem.hex", work / f"{label}.hex"
    hits_path, trace_path, res_path = work / f"{label}-hits.txt", work / f"{label}-trace.txt", \
        work / f"{label}-run.json"
    write_hex_words(mem_path, img.words)
    if order is None:
        order = np.arange(n)
    order = np.asarray(order, dtype=np.int64)
    if len(order) != n or not np.array_equal(np.sort(order), np.arange(n)):
        raise ValueError("order must be a permutation of the rays")
    write_hex_words(ray_path, encode_rays(rays.subset(order), cfg.fmt, ids=order).ravel())
    for p in (hits_path, trace_path, res_path):
        p.unlink(missing_ok=True)
    run = {"n_rays": n, "cfg_two_base": img.two_base, "cfg_classic_base": img.classic_base,
           "cfg_tri_base": img.tri_base,
           "dram_lat": cfg.dram_lat,
           "dram_cpl": LINE_BYTES * cfg.line_recs // cfg.dram_bytes_per_cycle,
           "dram_jit": cfg.dram_jit, "src_stall_pct": cfg.src_stall_pct,
           "sink_stall_pct": cfg.sink_stall_pct, "seed": cfg.seed, "result": str(res_path),
           "progress": progress, "reset_at": reset_at or 0,
           "poll_cycles": 20000 if cfg.sim == "verilator" else 2000}
    plus = [f"+mem={mem_path}", f"+rays={ray_path}", f"+hits={hits_path}"]
    # TNI_DEBUG=1: a cycle profile of TRV 0 and the IST at the end; =events: also
    # every ray in, memory request and response, and hit out
    if os.environ.get("TNI_DEBUG") in ("1", "events"):
        plus.append("+debug")
    if os.environ.get("TNI_DEBUG") == "events":
        plus.append("+debug_events")
    if trace:
        plus.append(f"+trace={trace_path}")
    sim.run(sim=cfg.sim, toplevel="tb_tni", modules=["tb_tni", *sim.all_rtl_modules()],
            test_module="tb.tni.frame", parameters=cfg.parameters(), build_id=cfg.build_id(),
            extra_env={"TNI_RUN": json.dumps(run)}, plusargs=plus, quiet=not progress, public=False,
            test_dir=work)
    if not res_path.exists():
        raise RuntimeError(f"the simulation wrote no result ({res_path}); see {work / 'sim.log'}")
    out = json.loads(res_path.read_text())
    if out["timeout"]:
        raise AssertionError(f"RTL timed out: {out['hits_done']} of {n} rays answered")
    hits = read_records(hits_path, 6)
    tr = read_records(trace_path, 8) if trace else None
    if model is None:
        model = traverse(cfg.arch, scene, rays, cfg.numerics(), cfg.stack_depth, trace=trace,
                         workers=os.cpu_count() or 1)
    hb, tb_, msgs = compare(model, hits, tr, cfg.fmt, n)
    ids = hits[:, 0].astype(np.int64)
    first = np.zeros(n, dtype=np.int64)
    first[ids[::-1]] = np.arange(len(ids))[::-1]
    h = hits[first]
    hit = h[:, 1].astype(bool)
    prim = np.where(hit, h[:, 2].astype(np.int64), -1)
    c = dict(out["counters"])
    c["rays"] = n
    res = Result(hit, prim, fp.decode(h[:, 3], cfg.fmt), fp.decode(h[:, 4], cfg.fmt),
                 fp.decode(h[:, 5], cfg.fmt), c)
    cycles = out["last_cycle"] - out["first_cycle"] + 1
    return RtlRun(result=res, model=model, rays=n, cycles=cycles, counters=c,
                  dram_bytes=out["dram_lines"] * LINE_BYTES * cfg.line_recs,
                  wall_s=time.time() - t0, sim_s=out["wall_s"], hit_mismatches=hb,
                  trace_mismatches=tb_, trace_checked=trace, first_mismatches=msgs,
                  resets=out["resets"])
