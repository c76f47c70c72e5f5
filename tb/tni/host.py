# SPDX-License-Identifier: MIT
"""Host side of an RTL run: memory image and rays in, hits and step traces out,
and the scoreboard against the golden model.

`run_rays` is one simulation: it writes the model's memory image and a ray batch
as binary word files, runs tb/hdl/tb_tni.v under cocotb (tb/tni/frame.py) with the
bench memories sized to them (`bench_sizes`), streams every step-trace record the
RTL writes through a pipe into the scoreboard (tb/tni/check.py) while the golden
model traces the same rays beside the simulator, then checks every hit: each hit
field bit for bit, and each ray's steps in order, naming the ray, step, cycle,
expected and actual record of the first difference.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import threading
import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from model import buses, bvh, fp
from model.report import CLOCK_MHZ
from model.bvh import Scene
from model.cli import UsageError
from model.fp import Format
from model.geometry import BOX_DIRECTED, MT, WATERTIGHT, Numerics
from model.layout import NULL, STORAGES
from model.rays import Rays, encode_rays
from model.traverse import Result
from tb.common import sim
from tb.tni import check, dram

ROOT = Path(__file__).resolve().parents[2]
LINE_BYTES = 64
ARCH_PARAM = {k: a.value for k, a in buses.ARCHS.items()}     # tni_top's ARCH
CORE_BLOCK = 256   # rays a core of tni_sys takes at a time: four 8x8 tiles (tb/tni/policy.py)
FRONTS = 8         # the primary rays' screen walk goes on this many fronts (policy.tile_order)


@dataclass
class RtlConfig:
    """Parameters of the RTL build and of the bench around it (DESIGN section 6)."""

    arch: str = "two"            # two: two-AABB TRV; single: the lean single-pipeline baseline; paper: the paper-style one
    fmt: Format = field(default_factory=lambda: Format(8, 23))   # triangle format
    box_fmt: Format | None = None   # box format; None: fmt
    storage: str = "full"        # nodes' and triangles' layout (model/layout.py STORAGES)
    box_quant: int = 0           # storage quantized: the child boxes' count bits (BOX_QUANT)
    cores: int = 0               # 0: the T&I unit alone (tni_top); N: tni_sys, N units and a shared L2
    l2_banks: int = 2            # the shared L2 (cores > 0): banks x sets x ways x 64-byte lines
    l2_sets: int = 512
    l2_ways: int = 8
    l2_pend: int = 256           # requests in flight per bank
    l2_mshr: int = 64            # outstanding misses per bank
    n_trv: int = 4
    n_ist: int = 1
    stack_depth: int = 8
    slots: int = 128             # rays in flight per TRV
    tri_test: str = MT
    box_rounding: str = BOX_DIRECTED
    box_ulps: int = 2
    box_stages: int = field(default_factory=lambda: sim.rtl_default("BOX_STAGES"))   # ray-AABB pipeline
    ist_stages: int | None = None   # ray-triangle pipeline; None: the RTL's default for tri_test
    l1t_sets: int = 64
    l1t_ways: int = 4
    l1t_ooo: int = 0             # 1: the node L1s' hits pass their misses
    l1i_sets: int = 128
    l1i_ways: int = 4
    line_recs: int = 1
    l1_pend: int = 128           # requests in flight per L1
    l1_mshr: int = 32            # outstanding misses per L1
    ist_jobq: int = 32           # jobs queued and in flight per IST lane
    ist_lanes: int = 1           # job lanes per IST, each with its triangle L1 (1, 2, 4)
    # the unit's memory port (cores = 0: a system's cores size theirs): line requests in
    # flight, and 1: the triangle L1s' requests first
    mem_outst: int = field(default_factory=lambda: sim.rtl_default("MEM_OUTST"))
    mem_ist_first: int = field(default_factory=lambda: sim.rtl_default("MEM_IST_FIRST"))
    # the ray distributor: rays dealt to a TRV in a row (0: to any TRV with room), and
    # a TRV with slots / ray_spill_div free slots takes a ray of a full TRV's block (0: none)
    ray_block: int = field(default_factory=lambda: sim.rtl_default("RAY_BLOCK"))
    ray_spill_div: int = field(default_factory=lambda: sim.rtl_default("RAY_SPILL_DIV"))
    stall_seed: int = 0          # != 0: random stalls on the unit's internal FIFOs
    mem_words_log2: int | None = None   # DRAM model size; None: sized to the scene (bench_sizes)
    max_rays_log2: int | None = None    # ray-source capacity of a run; None: sized to the batch
    sim: str = "verilator"
    # verification: a directory of generated bus headers that goes before rtl/include
    # (tb/tni/test_tni.py builds the RTL on a reordered model/buses.py table with it)
    include: str | None = None
    # bench, per run (no rebuild)
    dram_lat: int = 50           # cycles (100 ns at 500 MHz)
    dram_bytes_per_cycle: int = 16
    dram_jit: int = 0
    dram: str = "fixed"          # the DRAM model: fixed (dram_lat, dram_bytes_per_cycle) or a preset of tb/tni/dram.py
    core_block: int = CORE_BLOCK   # cores > 0: rays a core takes at a time (tb/tni/policy.py)
    fronts: int = FRONTS         # the send order's fronts (tb/tni/policy.py tile_order)
    src_stall_pct: int = 0
    sink_stall_pct: int = 0
    seed: int = 1

    def __post_init__(self):
        if self.ist_stages is None:
            self.ist_stages = sim.ist_stages_default(self.tri_test == WATERTIGHT)

    def parameters(self) -> dict:
        if self.mem_words_log2 is None or self.max_rays_log2 is None:
            raise ValueError("bench memories not sized: use bench_sizes()")
        bf = self.numerics().bfmt
        return {"ARCH": ARCH_PARAM[self.arch], "EXP_W": self.fmt.exp_w, "MAN_W": self.fmt.man_w,
                "BOX_EXP_W": bf.exp_w, "BOX_MAN_W": bf.man_w, "N_TRV": self.n_trv,
                "N_IST": self.n_ist, "STACK_DEPTH": self.stack_depth, "SLOTS": self.slots,
                "TRI_TEST": int(self.tri_test == WATERTIGHT),
                "DIRECTED": int(self.box_rounding == BOX_DIRECTED), "BOX_ULPS": self.box_ulps,
                "BOX_STAGES": self.box_stages, "IST_STAGES": self.ist_stages,
                "L1T_SETS": self.l1t_sets, "L1T_WAYS": self.l1t_ways, "L1T_OOO": self.l1t_ooo, "L1I_SETS": self.l1i_sets,
                "L1I_WAYS": self.l1i_ways, "LINE_RECS": self.line_recs,
                "L1_PEND": self.l1_pend, "L1_MSHR": self.l1_mshr, "IST_JOBQ": self.ist_jobq,
                "IST_LANES": self.ist_lanes, "MEM_OUTST": self.mem_outst,
                "MEM_IST_FIRST": self.mem_ist_first, "RAY_BLOCK": self.ray_block, "RAY_SPILL_DIV": self.ray_spill_div,
                "PACKED": int(self.storage != "full"), "QUANT": self.box_quant,
                "STALL_SEED": self.stall_seed, "MEM_WORDS": 1 << self.mem_words_log2,
                "MAX_RAYS": 1 << self.max_rays_log2, "N_CORE": self.cores, "L2_BANKS": self.l2_banks,
                "L2_SETS": self.l2_sets, "L2_WAYS": self.l2_ways, "L2_PEND": self.l2_pend,
                "L2_MSHR": self.l2_mshr}

    def build_id(self) -> str:
        """Readable and unique: the main parameters, then a hash of all of them."""
        p = self.parameters()
        digest = hashlib.sha1(repr((sorted(p.items()), self.include)).encode()).hexdigest()[:10]
        bf = self.numerics().bfmt
        box = "" if bf == self.fmt else f"-b{bf.exp_w}-{bf.man_w}"
        box += {"full": "", "packed": "-packed", "quantized": f"-q{self.box_quant}"}[self.storage]
        box += f"-c{self.cores}" if self.cores else ""
        return (f"tni-{self.arch}-{self.fmt.exp_w}-{self.fmt.man_w}{box}-t{self.n_trv}-i{self.n_ist}-"
                f"d{self.stack_depth}-s{self.slots}{'-stall' if self.stall_seed else ''}-{digest}")

    def numerics(self) -> Numerics:
        return Numerics(self.fmt, self.box_rounding, self.tri_test, box_ulps=self.box_ulps,
                        box_fmt=None if self.box_fmt == self.fmt else self.box_fmt,
                        box_quant=self.box_quant)

    def check(self):
        def pow2(name, v):
            if v < 1 or v & (v - 1):
                raise ValueError(f"{name}={v}: must be a power of two >= 1")
        if self.arch not in ARCH_PARAM:
            raise ValueError(f"ARCH={self.arch!r}: expected one of {', '.join(ARCH_PARAM)}")
        if self.storage not in STORAGES:
            raise ValueError(f"STORAGE={self.storage!r}: expected one of {', '.join(STORAGES)}")
        if (self.storage == "quantized") != (self.box_quant > 0):
            raise ValueError(f"STORAGE={self.storage} with BOX_QUANT={self.box_quant}: storage "
                             "quantized takes BOX_QUANT=k > 0, the others none")
        if self.box_quant and self.arch != "two":
            raise ValueError("STORAGE=quantized: quantized nodes are two-BVH nodes (ARCH=two)")
        self.numerics()     # BOX_QUANT's range
        if not 0 <= self.cores <= 16:
            raise ValueError(f"CORES={self.cores}: must be 0 (the unit alone) .. 16")
        if not 1 <= self.core_block < 1 << 31:
            raise ValueError(f"core block {self.core_block}: must be at least 1 ray")
        if not 1 <= self.fronts <= 1 << 16:
            raise ValueError(f"fronts {self.fronts}: must be 1 .. 65536")
        for n in ("l2_banks", "l2_sets", "l2_ways", "l2_pend", "l2_mshr"):
            pow2(n.upper(), getattr(self, n))
        if not 1 <= self.n_trv <= 16:
            raise ValueError(f"N_TRV={self.n_trv}: must be 1..16")
        if not 1 <= self.n_ist <= 8:
            raise ValueError(f"N_IST={self.n_ist}: must be 1..8")
        if not 1 <= self.stack_depth <= 64:
            raise ValueError(f"STACK_DEPTH={self.stack_depth}: must be 1..64")
        for n in ("slots", "l1t_sets", "l1i_sets", "line_recs", "l1_pend", "l1_mshr", "ist_jobq"):
            pow2(n.upper(), getattr(self, n))
        if self.ist_jobq < 2:
            raise ValueError(f"IST_JOBQ={self.ist_jobq}: must be a power of two >= 2")
        if self.l1t_ooo not in (0, 1):
            raise ValueError(f"L1T_OOO={self.l1t_ooo}: must be 0 (in order) or 1 (hits pass misses)")
        if self.ist_lanes not in (1, 2, 4) or self.ist_lanes > self.l1i_sets:
            raise ValueError(f"IST_LANES={self.ist_lanes}: must be 1, 2 or 4, and at most "
                             f"L1I_SETS={self.l1i_sets} (each lane's L1 takes L1I_SETS / IST_LANES sets)")
        pow2("MEM_OUTST", self.mem_outst)
        if self.cores and self.mem_outst != sim.rtl_default("MEM_OUTST"):
            raise ValueError(f"MEM_OUTST={self.mem_outst} with CORES={self.cores}: a core's requests "
                             "in flight are tni_sys's (its L1s' misses)")
        if self.mem_ist_first not in (0, 1):
            raise ValueError(f"MEM_IST_FIRST={self.mem_ist_first}: must be 0 (round robin) or 1 "
                             "(the triangle L1s' requests first)")
        if self.mem_ist_first and self.n_trv + self.n_ist * self.ist_lanes > 31:
            raise ValueError(f"MEM_IST_FIRST=1 with {self.n_trv + self.n_ist * self.ist_lanes} L1s: "
                             "the memory port's priority class takes at most 31 (N_TRV + N_IST x IST_LANES)")
        if not 0 <= self.ray_block <= 1 << 16:
            raise ValueError(f"RAY_BLOCK={self.ray_block}: must be 0 (any TRV with room) .. 65536")
        if not 0 <= self.ray_spill_div <= self.slots:
            raise ValueError(f"RAY_SPILL_DIV={self.ray_spill_div}: must be 0 (no ray leaves its home TRV) "
                             f".. SLOTS={self.slots} (a TRV with SLOTS / RAY_SPILL_DIV free slots takes one)")
        for n in ("box_stages", "ist_stages"):
            if not 1 <= getattr(self, n) <= 64:
                raise ValueError(f"{n.upper()}={getattr(self, n)}: must be 1..64")
        if self.slots < 2:
            raise ValueError(f"SLOTS={self.slots}: must be >= 2")
        if self.sim not in ("verilator", "icarus"):
            raise ValueError(f"SIM={self.sim!r}: expected verilator or icarus")
        dram.preset(self.dram)
        if (LINE_BYTES * self.line_recs) % self.dram_bytes_per_cycle:
            raise ValueError(f"dram_bytes_per_cycle={self.dram_bytes_per_cycle}: must divide "
                             f"the {LINE_BYTES * self.line_recs}-byte line")


# ------------------------------------------------------------- bench sizes

MEM_WORDS_LOG2_MAX = 30     # tni_top's 32-bit byte addresses: a memory image of 4 GiB
MAX_RAYS_LOG2_MAX = 24      # ray-source memory of one run (1 GiB); larger batches run in parts
# the smallest sizes of each simulator: Verilator's (32 MiB of DRAM, 2^20 rays a run)
# cover the shipped procedural scenes, so that they share one model build; Icarus
# elaborates memories slowly, so it gets the least
MIN_LOG2 = {"verilator": (23, 20), "icarus": (12, 6)}


class BenchLimitError(ValueError):
    """A scene or batch beyond what the bench or the RTL can hold; str() is one line."""


def _log2_ceil(n: int) -> int:
    return max(0, int(n - 1).bit_length())


def bench_sizes(cfg: "RtlConfig", words: int, rays: int) -> "RtlConfig":
    """cfg with its bench memories sized for a memory image of ``words`` words and
    runs of up to ``rays`` rays (sizes already set are checked instead)."""
    if words > 1 << MEM_WORDS_LOG2_MAX:
        raise BenchLimitError(
            f"memory image of {words * 4 / 2**20:.0f} MiB exceeds the "
            f"{(1 << MEM_WORDS_LOG2_MAX) * 4 >> 30} GiB the RTL addresses (32-bit byte addresses)")
    mw_min, mr_min = MIN_LOG2[cfg.sim]
    mw = cfg.mem_words_log2 if cfg.mem_words_log2 is not None else max(mw_min, _log2_ceil(words))
    mr = cfg.max_rays_log2 if cfg.max_rays_log2 is not None else \
        max(mr_min, min(MAX_RAYS_LOG2_MAX, _log2_ceil(rays)))
    if words > 1 << mw:
        raise BenchLimitError(f"memory image of {words} words does not fit the bench's "
                              f"{1 << mw}-word DRAM model (mem_words_log2={mw})")
    return replace(cfg, mem_words_log2=mw, max_rays_log2=mr)


# ------------------------------------------------------------- one run

@dataclass
class RtlRun:
    result: Result                   # the RTL's hits, the RTL's counters
    model: Result                    # the golden model's hits and counters (no trace)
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
    rule_errors: int = 0                    # valid/ready rule breaks on tni_top's streams
    resets: int = 0
    model_steps: np.ndarray | None = None   # the model's steps per ray
    bad_rays: np.ndarray | None = None      # rays whose hit or steps differ
    trace_records: int = 0                  # step records compared
    max_open_chunks: int = 0                # model chunks held at once by the checker
    files: dict = field(default_factory=dict)   # bench files of the run (image, rays, hits): bytes
    dram: dict = field(default_factory=dict)    # the DRAM model's counters (tb/tni/dram.py STATS)
    l2: dict = field(default_factory=dict)      # the shared L2's hits and misses (a system build)
    core_rays: list = field(default_factory=list)   # rays each core took (one entry: the unit alone)
    trv_rays: list = field(default_factory=list)    # rays each TRV took (core c's TRV t: c * N_TRV + t)

    @property
    def mismatches(self) -> int:
        return self.hit_mismatches + self.trace_mismatches + self.rule_errors

    def mrps(self, clock_mhz: float = CLOCK_MHZ) -> float:
        return self.rays / (self.cycles / clock_mhz) if self.cycles else 0.0

    def summary(self) -> dict:
        d = {k: v for k, v in asdict(self).items()
             if k not in ("result", "model", "model_steps", "bad_rays")}
        d["mrps_500mhz"] = self.mrps()
        d["cycles_per_wall_s"] = self.cycles / self.sim_s if self.sim_s else None
        return d


VERBOSE = os.environ.get("VERBOSE", "0") == "1"    # the simulator's own log on the terminal


class Progress:
    """A progress bar of the rays answered, read from the file the cocotb test
    rewrites as the simulation runs (tb/tni/frame.py); the simulator's log goes to
    sim.log in the run's directory unless VERBOSE=1."""

    def __init__(self, path: Path, n: int, label: str):
        from tqdm import tqdm
        path.unlink(missing_ok=True)
        self.path, self._stop = path, threading.Event()
        tty = sys.stderr.isatty()
        self.bar = tqdm(total=n, desc=f"{label:>10}", unit="ray", unit_scale=True, leave=False,
                        file=sys.stderr, mininterval=0.5 if tty else 30, dynamic_ncols=True)
        self._t = threading.Thread(target=self._run, daemon=True)
        self._t.start()

    def _run(self):
        while not self._stop.wait(0.5):
            try:
                p = json.loads(self.path.read_text())
            except (OSError, ValueError):
                continue
            self.bar.set_postfix_str(f"{p['cycles_per_s'] / 1e3:.0f}K cycles/s", refresh=False)
            self.bar.update(p["hits_done"] - self.bar.n)     # drawn at most every mininterval

    def close(self):
        self._stop.set()
        self._t.join()
        self.bar.close()
        self.path.unlink(missing_ok=True)


def write_words(path: Path, words: np.ndarray):
    """Big-endian 32-bit words: what the bench's $fread loads into a memory."""
    np.ascontiguousarray(words, dtype=np.uint32).astype(">u4").tofile(path)


def _write_image(path: Path, words: np.ndarray):
    """The memory image, rewritten only when it changed (frames reuse it per ray kind)."""
    digest = hashlib.sha1(np.ascontiguousarray(words, dtype=np.uint32).view(np.uint8)).hexdigest()
    stamp = path.with_suffix(".sha1")
    if path.exists() and stamp.exists() and stamp.read_text() == digest:
        return
    write_words(path, words)
    stamp.write_text(digest)


def run_rays(scene: Scene, rays: Rays, cfg: RtlConfig, work: Path, *, image=None,
             trace: bool = True, reset_at: int | None = None, progress: bool = False,
             model: Result | None = None, label: str = "rays",
             order: np.ndarray | None = None, chunk_rays: int = check.CHUNK_RAYS,
             block_records: int = check.BLOCK_RECORDS) -> RtlRun:
    """Simulate one batch of rays through the RTL and score it against the model.

    order: the sequence in which the ray source sends the rays (a permutation;
    default: as given).  Ray ids stay the indices into ``rays``.  model: the golden
    model's Result for these rays (with its trace if steps are checked); by default
    the model runs here, chunk_rays rays at a time in send order, beside the
    simulator, and the step traces stream through a pipe into the checker
    (tb/tni/check.py) block_records at a time: memory stays bounded whatever the
    frame."""
    n = len(rays)
    if n == 0:
        raise ValueError("no rays to simulate")
    # TNI_RATE=N: the run's throughput over time, a line every N cycles (tb_tni.v +rate);
    # checked before any work (the model's process is forked below)
    rate_every = os.environ.get("TNI_RATE", "")
    if rate_every and (not rate_every.isdigit() or int(rate_every) < 1):
        raise UsageError(f"TNI_RATE={rate_every!r}: expected the cycles between lines, a positive integer")
    t0 = time.time()
    work = Path(work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    img = image if image is not None else bvh.memory_image(scene)
    if (img.storage, img.box_quant) != (cfg.storage, cfg.box_quant):
        raise ValueError(f"the memory image is in {img.storage} storage (box_quant {img.box_quant}), "
                         f"the RTL built for {cfg.storage} (box_quant {cfg.box_quant})")
    cfg = bench_sizes(cfg, len(img.words), n)
    cfg.check()
    if n > 1 << cfg.max_rays_log2:
        raise BenchLimitError(f"{n} rays: the bench holds at most {1 << cfg.max_rays_log2} per run")
    mem_path, ray_path = work / "mem.bin", work / f"{label}-rays.bin"
    hits_path, trace_path, res_path = work / f"{label}-hits.bin", work / f"{label}-trace.pipe", \
        work / f"{label}-run.json"
    prog_path = work / f"{label}-progress.json"
    _write_image(mem_path, img.words)
    if order is None:
        order = np.arange(n)
    order = np.asarray(order, dtype=np.int64)
    if len(order) != n or not np.array_equal(np.sort(order), np.arange(n)):
        raise ValueError("order must be a permutation of the rays")
    # the ray memory holds the rays in send order; the bench's ray sources take
    # them cfg.core_block at a time (policy.CORE_BLOCK), a core as it has room
    write_words(ray_path, encode_rays(rays.subset(order), cfg.fmt, ids=order, box_fmt=cfg.box_fmt).ravel())
    for p in (hits_path, res_path):
        p.unlink(missing_ok=True)
    if model is not None:
        models = check.ModelChunks(n, order, trace=trace, full=model)
    else:
        models = check.ModelChunks(n, order, trace=trace, chunk=chunk_rays,
                                   job=(cfg.arch, scene, rays, cfg.numerics(), cfg.stack_depth))
    models.start()               # forks the model process: before any pipe is open
    run = {"n_rays": n, "core_block": cfg.core_block,
           "cfg_two_base": img.two_base, "cfg_classic_base": img.classic_base,
           "cfg_tri_base": img.tri_base,
           "dram_lat": cfg.dram_lat,
           "dram_cpl": LINE_BYTES * cfg.line_recs // cfg.dram_bytes_per_cycle,
           "dram_jit": cfg.dram_jit, "src_stall_pct": cfg.src_stall_pct,
           "sink_stall_pct": cfg.sink_stall_pct, "seed": cfg.seed, "result": str(res_path),
           "progress": str(prog_path) if progress else "", "reset_at": reset_at or 0,
           "poll_cycles": 20000 if cfg.sim == "verilator" else 2000}
    plus = [f"+mem={mem_path}", f"+rays={ray_path}", f"+hits={hits_path}"]
    if cfg.dram != "fixed":
        plus += dram.plusargs(dram.preset(cfg.dram), round(1000 * sim.PERIOD_NS), LINE_BYTES * cfg.line_recs)
    # TNI_DEBUG=1: a cycle profile of TRV 0 and the IST at the end; =events: also
    # every ray in, memory request and response, and hit out
    if os.environ.get("TNI_DEBUG") in ("1", "events"):
        plus.append("+debug")
    if os.environ.get("TNI_DEBUG") == "events":
        plus.append("+debug_events")
    if rate_every:
        plus += [f"+rate={work / f'{label}-rate.txt'}", f"+rate_every={rate_every}"]
    checker = reader = bar = None
    try:
        try:
            if progress:
                bar = Progress(prog_path, n, label)
            if trace:
                checker = check.TraceChecker(models)
                reader = check.PipeReader(trace_path, checker, block_records)
                plus.append(f"+trace={trace_path}")
            sim.run(sim=cfg.sim, toplevel="tb_tni", modules=["tb_tni", "tb_dram", "tni_rule_check", *sim.all_rtl_modules()],
                    test_module="tb.tni.frame", parameters=cfg.parameters(),
                    build_id=cfg.build_id(), extra_env={"TNI_RUN": json.dumps(run)},
                    plusargs=plus, quiet=not VERBOSE, public=False, test_dir=work,
                    includes=[Path(cfg.include)] if cfg.include else None)
        finally:
            if bar is not None:
                bar.close()
            if reader is not None:
                reader.close()
        if not res_path.exists():
            raise RuntimeError(f"the simulation wrote no result ({res_path}); see {work / 'sim.log'}")
        out = json.loads(res_path.read_text())
        if out["timeout"]:
            raise AssertionError(f"RTL timed out: {out['hits_done']} of {n} rays answered")
        files = {str(p): p.stat().st_size for p in (mem_path, ray_path, hits_path) if p.exists()}
        hits = check.read_hits(hits_path)
        tb_, msgs, tbad = checker.finish() if checker is not None else (0, [], np.zeros(0, np.int64))
        models.finish()
    finally:
        models.close()
    hbad, hmsgs, h = check.check_hits(models, hits, cfg.fmt)
    hit = h[:, 1].astype(bool)
    prim = np.where(hit, h[:, 2].astype(np.int64), -1)
    c = dict(out["counters"])
    c["rays"] = n
    res = Result(hit, prim, fp.decode(h[:, 3], cfg.fmt), fp.decode(h[:, 4], cfg.fmt),
                 fp.decode(h[:, 5], cfg.fmt), c)
    cycles = out["last_cycle"] - out["first_cycle"] + 1
    return RtlRun(result=res, model=models.result(keep_trace=True), rays=n, cycles=cycles,
                  counters=c, dram_bytes=out["dram_lines"] * LINE_BYTES * cfg.line_recs,
                  wall_s=time.time() - t0, sim_s=out["wall_s"], hit_mismatches=len(hbad),
                  trace_mismatches=tb_, trace_checked=trace,
                  first_mismatches=hmsgs + msgs + ([f"{out['rule_errors']} cycles break the "
                                                    "valid/ready rule (simulator log)"]
                                                   if out["rule_errors"] else []),
                  rule_errors=out["rule_errors"],
                  resets=out["resets"], model_steps=models.steps if trace else None,
                  bad_rays=np.union1d(hbad, tbad), trace_records=checker.records if checker else 0,
                  max_open_chunks=models.max_open, files=files, dram=out["dram"], l2=out["l2"],
                  core_rays=out["core_rays"], trv_rays=out["trv_rays"])
