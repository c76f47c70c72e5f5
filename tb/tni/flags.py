# SPDX-License-Identifier: MIT
"""The command-line flags of a T&I build and of the bench around it, defined once for
the tools that run the unit: `python -m tb.tni.main` (what `make sim` runs) and
bench/rtl_frame.py.  Each flag names the RtlConfig fields it sets
(tb/tni/host.py), and its default is RtlConfig's, so a default changed there (or in
rtl/include/tni_defaults.vh, which RtlConfig reads) is every tool's default."""

from __future__ import annotations

from model.cli import tri_test
from model.geometry import BOX_DIRECTED, BOX_RNE
from tb.common import sim
from tb.tni import dram
from tb.tni.host import RtlConfig

# flag, the RtlConfig fields it sets, add_argument's keywords (type int unless given)
BUILD_FLAGS = (
    ("--cores", ("cores",), {"help": "0: the T&I unit alone; N: a system of N units sharing an L2 (tni_sys)"}),
    ("--l2-banks", ("l2_banks",), {"help": "banks of the shared L2 (cores > 0)"}),
    ("--l2-sets", ("l2_sets",), {"help": "sets of each L2 bank (64-byte lines)"}),
    ("--l2-ways", ("l2_ways",), {"help": "ways of each L2 bank"}),
    ("--n-trv", ("n_trv",), {"help": "TRVs a unit"}),
    ("--n-ist", ("n_ist",), {"help": "ISTs a unit"}),
    ("--stack-depth", ("stack_depth",), {"help": "short-stack entries a ray"}),
    ("--slots", ("slots",), {"help": "rays in flight per TRV"}),
    ("--l1-sets", ("l1t_sets",), {"help": "sets of each TRV's node L1"}),
    ("--ist-l1-sets", ("l1i_sets",), {"help": "sets of the triangle L1 (each IST lane takes its share)"}),
    ("--l1-ways", ("l1t_ways", "l1i_ways"), {"help": "ways of every L1"}),
    ("--l1-pend", ("l1_pend",), {"help": "requests in flight per L1"}),
    ("--l1-mshr", ("l1_mshr",), {"help": "outstanding misses per L1"}),
    ("--line-recs", ("line_recs",), {"help": "records per L1 line"}),
    ("--ist-jobq", ("ist_jobq",), {"help": "jobs queued and in flight per IST lane"}),
    ("--ist-lanes", ("ist_lanes",), {"help": "job lanes per IST, each with its share of the triangle L1 (1, 2, 4)"}),
    ("--node-l1-ooo", ("l1t_ooo",), {"choices": [0, 1], "help": "1: the node L1s' hits pass their misses"}),
    ("--mem-outst", ("mem_outst",), {"help": "line requests in flight on the memory port (power of two)"}),
    ("--mem-ist-first", ("mem_ist_first",), {"choices": [0, 1],
                                             "help": "1: the triangle L1s' line requests go first to memory, "
                                                     "0: round robin"}),
    ("--ray-block", ("ray_block",), {"help": "rays dealt to a TRV in a row (0: each to any TRV with room)"}),
    ("--ray-spill-div", ("ray_spill_div",), {"help": "a TRV with SLOTS / this many free slots takes a ray of a "
                                                     "full TRV's block (0: none does)"}),
    ("--box-stages", ("box_stages",), {"help": "ray-AABB pipeline stages"}),
    ("--ist-stages", ("ist_stages",), {"default": None,
                                       "help": f"ray-triangle pipeline stages (default "
                                               f"{sim.ist_stages_default(False)} Moller-Trumbore, "
                                               f"{sim.ist_stages_default(True)} watertight)"}),
    ("--tri-test", ("tri_test",), {"type": tri_test, "metavar": "{mt,wt,watertight}",
                                   "help": "triangle test: Moller-Trumbore (mt) or watertight (wt)"}),
    ("--box-rounding", ("box_rounding",), {"type": str, "choices": [BOX_DIRECTED, BOX_RNE],
                                           "help": "the ray-AABB tests' rounding: directed (conservative) "
                                                   "or to nearest"}),
    ("--dram", ("dram",), {"type": str, "choices": list(dram.MODELS),
                           "help": "the DRAM model: fixed (--dram-latency, --dram-bytes-per-cycle) "
                                   "or lpddr3 (tb/tni/dram.py)"}),
    ("--dram-latency", ("dram_lat",), {"help": "cycles (the fixed model)"}),
    ("--dram-bytes-per-cycle", ("dram_bytes_per_cycle",), {"help": "bytes a cycle (the fixed model)"}),
    ("--dram-jitter", ("dram_jit",), {"help": "extra random latency, cycles"}),
    ("--stall", ("src_stall_pct", "sink_stall_pct"), {"help": "%% random stalls at the ray source and hit sink"}),
    ("--fronts", ("fronts",), {"help": "the primary rays' Morton walk on this many fronts at once "
                                       "(tb/tni/policy.py)"}),
)


def _dest(flag: str) -> str:
    return flag[2:].replace("-", "_")


def add_build_args(ap, only=None):
    """The flags of BUILD_FLAGS (only: those named) on the parser `ap`, with
    RtlConfig's defaults."""
    base = RtlConfig()
    added = []
    for flag, fields, kw in BUILD_FLAGS:
        if only is not None and flag not in only:
            continue
        kw = {"type": int, **kw}
        if "default" not in kw:
            kw["default"] = getattr(base, fields[0])
            kw["help"] = f"{kw.get('help', flag[2:])} (default %(default)s)"
        ap.add_argument(flag, **kw)
        added.append(flag)
    # build_kwargs reads these flags only: a tool's own option of the same name
    # (bench/table2.py's --cores, a list) is not a build flag
    ap.set_defaults(_build_flags=tuple(added))


def build_kwargs(args) -> dict:
    """RtlConfig's keywords from the parsed flags (a flag left at None: RtlConfig's own
    default, which may depend on other fields)."""
    kw = {}
    for flag, fields, _ in BUILD_FLAGS:
        if flag not in args._build_flags:
            continue
        v = getattr(args, _dest(flag))
        if v is not None:
            kw.update(dict.fromkeys(fields, v))
    return kw
