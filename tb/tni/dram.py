# SPDX-License-Identifier: MIT
"""The benches' DRAM models (tb/hdl/tb_dram.v): their settings, the LPDDR3 preset,
and the LPDDR model once more in Python, request by request, to check the RTL
bench's against (tb/dram/test_dram.py) and to state what a figure assumes.

* ``fixed``: the bench's model until now, and its default: a line every
  ``dram_cpl`` cycles on the data bus, ``dram_lat`` cycles after its bus slot
  (tb/tni/host.py RtlConfig: 16 B/cycle, 50 cycles).
* ``lpddr3``: an LPDDR-class device model (tb_dram.v's header has the rules):
  channels x banks, an open row per bank, ACT/PRE/READ timings, refresh.

The LPDDR3 preset is the paper's memory ("1 GHz, 32-bit, 2-channel, close to
LPDDR3"): two x32 channels at tCK = 1 ns, double data rate, so 2 x 4 B x 2 / 1 ns
= 16 GB/s peak (32 B per cycle of the unit's 500 MHz clock).  Its timings are
JEDEC JESD209-3 LPDDR3's (the speed bin up to 1066 MHz: RL = 16; tRCD and tRPpb
max(18 ns, 3 tCK), tRAS max(42 ns, 3 tCK), tRRD max(10 ns, 2 tCK), tFAW max(50 ns,
8 tCK), tRTP max(7.5 ns, 4 tCK), BL 8, tREFI 3.9 us, tRFCab 130 ns for a 4 Gb
die; 8 banks, 1,024 columns of 32 bits: a 4 KiB row per channel).  The
controller's own latency (queues, PHY, the interconnect) is not JEDEC's: ``ctrl_ns``,
0 in the preset, so its latencies are the device's alone.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LINE_BYTES = 64


@dataclass(frozen=True)
class Lpddr:
    """An LPDDR-class memory: organisation and JEDEC-style timings (ns, or tCK
    where JEDEC counts clocks; each timing at least its `min_ck` clocks)."""

    name: str = "lpddr3"
    channels: int = 2
    banks: int = 8
    row_bytes: int = 4096         # a row (page) of one channel
    bus_bits: int = 32            # per channel
    tck_ns: float = 1.0           # the DRAM clock; data on both edges
    rl: int = 16                  # READ latency, tCK
    bl: int = 8                   # burst length (a 64-byte line on x32 is two bursts)
    trcd_ns: float = 18.0
    trp_ns: float = 18.0          # per-bank precharge (tRPpb)
    tras_ns: float = 42.0
    trrd_ns: float = 10.0
    tfaw_ns: float = 50.0
    trtp_ns: float = 7.5
    trefi_ns: float = 3900.0      # 0: no refresh
    trfc_ns: float = 130.0        # all-bank refresh (tRFCab)
    ctrl_ns: float = 0.0          # controller, PHY and interconnect, each response (not JEDEC)

    # JEDEC's lower bounds in clocks: max(x ns, n tCK)
    MIN_CK = {"trcd": 3, "trp": 3, "tras": 3, "trrd": 2, "tfaw": 8, "trtp": 4}

    def check(self, line_bytes: int = LINE_BYTES):
        for n in ("channels", "banks"):
            v = getattr(self, n)
            if v < 1 or v & (v - 1):
                raise ValueError(f"DRAM {n}={v}: must be a power of two")
        if self.channels > 8 or self.banks > 16:
            raise ValueError(f"DRAM {self.channels} channels x {self.banks} banks: the bench holds "
                             "at most 8 x 16")
        lines = self.row_bytes // line_bytes
        if self.row_bytes % line_bytes or lines & (lines - 1):
            raise ValueError(f"DRAM row_bytes={self.row_bytes}: must be a power-of-two count of "
                             f"{line_bytes}-byte lines")
        if self.bus_bits % 8 or (line_bytes * 8) % (2 * self.bus_bits):
            raise ValueError(f"DRAM bus_bits={self.bus_bits}: a {line_bytes}-byte line must take "
                             "whole clocks on it")
        if self.tck_ns <= 0:
            raise ValueError(f"DRAM tck_ns={self.tck_ns}: must be positive")

    @property
    def tck_ps(self) -> int:
        return round(self.tck_ns * 1000)

    def ps(self, name: str) -> int:
        """A timing in picoseconds, rounded up to whole clocks (commands go on edges)."""
        ns = getattr(self, f"{name}_ns")
        ck = max(math.ceil(round(ns * 1000) / self.tck_ps), self.MIN_CK.get(name, 0))
        return ck * self.tck_ps

    def burst_ps(self, line_bytes: int = LINE_BYTES) -> int:
        """A line's time on its channel's data bus."""
        return line_bytes * 8 // (2 * self.bus_bits) * self.tck_ps

    def peak_bytes_per_ns(self) -> float:
        return self.channels * self.bus_bits / 8 * 2 / self.tck_ns

    def timings_ps(self, line_bytes: int = LINE_BYTES) -> dict:
        return {"tck": self.tck_ps, "rl": self.rl * self.tck_ps, "burst": self.burst_ps(line_bytes),
                **{n: self.ps(n) for n in ("trcd", "trp", "tras", "trrd", "tfaw", "trtp")},
                "trefi": round(self.trefi_ns * 1000), "trfc": self.ps("trfc") if self.trefi_ns else 0,
                "ctrl": round(self.ctrl_ns * 1000)}

    def latencies_ns(self, line_bytes: int = LINE_BYTES) -> dict:
        """What the model answers an idle memory, request to data, by the rules:
        a row hit, an empty bank and a row miss (another row open, its tRAS past)."""
        t = self.timings_ps(line_bytes)
        hit = t["rl"] + t["burst"] + t["ctrl"]
        return {"row_hit": hit / 1000, "row_empty": (t["trcd"] + hit) / 1000,
                "row_miss": (t["trp"] + t["trcd"] + hit) / 1000}


PRESETS = {"lpddr3": Lpddr()}
# tb_dram.v's counters (and tb_tni's dram_<name> ports): the LPDDR model's row
# hits, misses and empties, its data buses' busy picoseconds, requests a refresh delayed
STATS = ("row_hits", "row_misses", "row_empties", "bus_ps", "refresh_waits")
ROWS = STATS[:3]      # every line request is one of these
MODELS = ("fixed", *PRESETS)


def preset(name: str) -> Lpddr | None:
    """The model of a name: None for the fixed one."""
    if name == "fixed":
        return None
    if name not in PRESETS:
        raise ValueError(f"DRAM={name!r}: expected one of {', '.join(MODELS)}")
    return PRESETS[name]


def plusargs(mem: Lpddr | None, unit_ps: int, line_bytes: int = LINE_BYTES) -> list[str]:
    """tb_dram.v's settings of a run (none for the fixed model)."""
    if mem is None:
        return []
    mem.check(line_bytes)
    t = mem.timings_ps(line_bytes)
    args = {"model": 1, "ch_log2": mem.channels.bit_length() - 1, "banks_log2": mem.banks.bit_length() - 1,
            "row_lines_log2": (mem.row_bytes // line_bytes).bit_length() - 1,
            "unit_ps": unit_ps, "tck_ps": t["tck"], "rl": mem.rl, "burst_ps": t["burst"],
            **{f"{n}_ps": t[n] for n in ("trcd", "trp", "tras", "trrd", "tfaw", "trtp", "trefi", "trfc",
                                         "ctrl")}}
    return [f"+dram_{k}={v}" for k, v in args.items()]


def describe(mem: Lpddr | None, cfg) -> str:
    """One line: what a run's memory is (cfg: the run's RtlConfig)."""
    if mem is None:
        return f"fixed: {cfg.dram_bytes_per_cycle} B/cycle, {cfg.dram_lat} cycles"
    return (f"{mem.name}: {mem.channels} x {mem.bus_bits}-bit at {1 / mem.tck_ns:g} GHz DDR, "
            f"{mem.peak_bytes_per_ns():g} GB/s peak, {mem.banks} banks, RL {mem.rl}")


def peak_bytes_per_cycle(cfg, clock_mhz: float) -> float:
    """The memory's peak bandwidth in bytes per cycle of the unit (cfg: RtlConfig)."""
    mem = preset(cfg.dram)
    return cfg.dram_bytes_per_cycle if mem is None else mem.peak_bytes_per_ns() * 1000 / clock_mhz


def simulate(addr: np.ndarray, accept: np.ndarray, mem: Lpddr, unit_ps: int, line_bytes: int = LINE_BYTES) -> dict:
    """tb_dram.v's LPDDR model in Python: the cycle each request's data is ready
    (in request order), given the byte addresses and the cycles they were
    accepted in; and the counters.  One request at a time (the state is sequential)."""
    mem.check(line_bytes)
    t_ = mem.timings_ps(line_bytes)
    tck, rl, burst = t_["tck"], t_["rl"], t_["burst"]
    ch_log2, bank_log2 = mem.channels.bit_length() - 1, mem.banks.bit_length() - 1
    rl_log2 = (mem.row_bytes // line_bytes).bit_length() - 1
    nb = mem.channels * mem.banks
    b_open = [False] * nb
    b_row, b_act, b_cas, b_pre, b_ref = [0] * nb, [0] * nb, [0] * nb, [0] * nb, [0] * nb
    c_bus = [0] * mem.channels
    c_faw = [[0] * 4 for _ in range(mem.channels)]
    c_acts = [0] * mem.channels
    out = np.zeros(len(addr), dtype=np.int64)
    n = {"row_hits": 0, "row_misses": 0, "row_empties": 0, "refresh_waits": 0}
    last = 0
    for i, (a, c) in enumerate(zip(addr.tolist(), accept.tolist())):
        line = a // line_bytes
        ch = line & (mem.channels - 1)
        rest = line >> ch_log2
        b = ch * mem.banks + ((rest >> rl_log2) & (mem.banks - 1))
        row = rest >> (rl_log2 + bank_log2)
        t = -(-c * unit_ps // tck) * tck

        def plan(t, is_open):
            """(counter, ACT or None, READ, data) of this request from t; nothing kept."""
            if is_open and b_row[b] == row:
                kind, act, cas = "row_hits", None, max(t, b_cas[b])
            else:
                kind = "row_misses" if is_open else "row_empties"
                act = max(t, b_pre[b]) + t_["trp"] if is_open else t
                if c_acts[ch]:
                    act = max(act, c_faw[ch][3] + t_["trrd"])
                if c_acts[ch] == 4:
                    act = max(act, c_faw[ch][0] + t_["tfaw"])
                cas = act + t_["trcd"]
            data = max(cas + rl, c_bus[ch])
            return kind, act, data - rl, data
        kind, act, cas, data = plan(t, b_open[b])
        if t_["trefi"]:
            k = cas // t_["trefi"]
            in_win = k > 0 and cas - k * t_["trefi"] < t_["trfc"]
            if k > b_ref[b] and (b_open[b] or in_win):
                # a refresh since the bank's last READ closed its row, or this READ
                # falls in one: an ACT after the refresh's end
                kind, act, cas, data = plan(max(t, (k if in_win else b_ref[b] + 1) * t_["trefi"] + t_["trfc"]),
                                            False)
                n["refresh_waits"] += 1
            b_ref[b] = cas // t_["trefi"]
        n[kind] += 1
        if act is not None:
            c_faw[ch] = c_faw[ch][1:] + [act]
            c_acts[ch] = min(4, c_acts[ch] + 1)
            b_open[b], b_row[b], b_act[b] = True, row, act
        c_bus[ch] = data + burst
        b_cas[b] = cas + burst
        b_pre[b] = max(b_act[b] + t_["tras"], cas + t_["trtp"])
        ready = max(-(-(data + burst + t_["ctrl"]) // unit_ps), last)
        out[i] = last = ready
    return {"ready": out, **n, "bus_ps": burst * len(addr)}


def run_requests(addr: np.ndarray, wait: np.ndarray, mem: Lpddr | None, work, *, lat: int = 50,
                 bytes_per_cycle: int = 16, sim_name: str = "verilator") -> dict:
    """Requests straight into tb_dram (tb/hdl/tb_dram_bench.v), one a cycle while
    its queue has room; wait[i]: request i only once every earlier one is answered.
    Returns the accept and response cycles of every request and the counters."""
    from pathlib import Path
    import json
    from tb.common import sim
    n = len(addr)
    if n == 0:
        raise ValueError("no requests")
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    words = np.stack([np.asarray(addr, np.uint64), np.asarray(wait, np.uint64)], axis=1).astype(np.uint32)
    np.ascontiguousarray(words.ravel()).astype(">u4").tofile(work / "reqs.bin")
    for f in ("acc.bin", "rsp.bin", "result.json"):
        (work / f).unlink(missing_ok=True)
    log2 = max(10, int(n - 1).bit_length())
    run = {"n_reqs": n, "dram_lat": lat, "dram_cpl": LINE_BYTES // bytes_per_cycle,
           "result": str(work / "result.json")}
    sim.run(sim=sim_name, toplevel="tb_dram_bench", modules=["tb_dram_bench", "tb_dram"],
            test_module="tb.dram.bench", parameters={"MAX_REQS": 1 << log2}, build_id=f"dram-bench-{log2}",
            extra_env={"TNI_DRAM_RUN": json.dumps(run)}, test_dir=work,
            plusargs=[f"+reqs={work / 'reqs.bin'}", f"+acc={work / 'acc.bin'}", f"+rsp={work / 'rsp.bin'}",
                      *plusargs(mem, round(1000 * sim.PERIOD_NS))])
    res = work / "result.json"
    if not res.exists():
        raise RuntimeError(f"the DRAM bench wrote no result; see {work / 'sim.log'}")
    acc, rsp = (np.fromfile(work / f, dtype="<u8").astype(np.int64) for f in ("acc.bin", "rsp.bin"))
    if len(acc) != n or len(rsp) != n:
        raise AssertionError(f"DRAM bench: {len(acc)} requests accepted and {len(rsp)} answered of {n}")
    return {"accept": acc, "response": rsp, "unit_ps": round(1000 * sim.PERIOD_NS),
            **json.loads(res.read_text())}
