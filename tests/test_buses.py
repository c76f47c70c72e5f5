# SPDX-License-Identifier: MIT
"""model/buses.py: the one definition of the unit's internal buses, counters,
trace kinds and rounding modes, and the headers generated from it."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from model import buses as B
from model import fp
from model import traverse as T

ROOT = Path(__file__).resolve().parents[1]


def test_generated_headers_are_current():
    assert B.stale_headers() == [], "rtl/include/tni_bus*.vh are stale: run `make layout`"


def test_a_changed_table_makes_the_headers_stale(tmp_path):
    B.write_verilog_headers(tmp_path)
    assert B.stale_headers(tmp_path) == []
    swapped = B.reordered(B.TOKEN, "node", "cur")
    assert B.stale_headers(tmp_path, swapped) == ["tni_bus_tok.vh"]
    (tmp_path / "tni_bus.vh").unlink()
    assert "tni_bus.vh" in B.stale_headers(tmp_path)


@pytest.mark.parametrize("w", [32, 24, 16])
def test_fields_tile_each_bus(w):
    sym = dict(W=w, BW=w // 2, SW=7, ST_W=3, TAG_W=9, LANE_W=1)
    for bus in B.BUSES:
        lay = B.field_layout(bus, **sym)
        pos = 0
        for f in bus.fields:
            off, width = lay[f.name]
            assert off == pos and width > 0, (bus.name, f.name)
            pos += width
        assert pos == B.bits(bus, **sym)
    # the triangle format's 11 floats and the box format's 11 (inv, both origins, btmin, btmax)
    assert B.bits(B.RAY, W=32, BW=16) == 39 + 11 * 32 + 11 * 16
    assert B.bits(B.JOB, W=w) == B.bits(B.JRAY, W=w) + 49
    assert B.field_layout(B.TOKEN, SW=7, ST_W=1)["slot"] == (65, 7)


def test_reordering_moves_offsets_only():
    swapped = {b.name: b for b in B.reordered(B.JLIST, "first", "count")}["JLIST"]
    assert B.field_layout(swapped, W=32) == {"count": (0, 17), "first": (17, 32)}
    assert B.bits(swapped, W=32) == B.bits(B.JLIST, W=32)


def test_headers_name_the_models_constants():
    text = (ROOT / "rtl" / "include" / "tni_bus.vh").read_text()
    vals = {k: int(v) for k, v in re.findall(r"\b((?:K|A|RM)_[A-Z]+) = \d+'d(\d+)", text)}
    for k, v in B.KINDS.items():
        assert vals[f"K_{k}"] == v == getattr(T, f"K_{k}")
    for k, v in B.ACTIONS.items():
        assert vals[f"A_{k}"] == v == getattr(T, f"A_{k}")
    for k in ("RNE", "RTZ", "RDN", "RUP"):
        assert vals[f"RM_{k}"] == getattr(fp, k)
    cts = re.findall(r"localparam integer CT_(\w+) = (\d+);", text)
    assert [n.lower() for n, _ in cts] == B.COUNTER_NAMES
    assert [int(i) for _, i in cts] == list(range(len(B.COUNTER_NAMES)))


def test_a_width_may_only_use_its_headers_symbols():
    bad = B.Bus("BAD", "BD", (B.BusField("slot", "SW"),), "uses SW in tni_bus.vh")
    with pytest.raises(ValueError, match="BAD: uses \\['SW'\\]"):
        B.verilog_headers((*B.BUSES, bad))
    with pytest.raises(ValueError, match="not k \\* SYMBOL"):
        B.field_layout(B.Bus("X", "X", (B.BusField("a", "W - 1"),), ""), W=32)


# signals sliced with numbers that are not buses: LFSR taps, pipeline registers
# (tni_preg's r) and lane arrays, generate-block indices, narrowing of counters and
# queue pointers
NOT_BUSES = {"lfsr", "STALL_SEED", "r", "valid_q", "t_near", "t_far", "k", "g_trv", "g_ist", "g_core",
             "cycle", "q_rd", "q_wr", "a1_cnt",
             "ch", "b", "row"}    # tb_dram.v: 64-bit address arithmetic cut to index widths
LITERAL_SLICE = re.compile(r"\b(\w+)\[(\d+)(\s*(:|\+:|-:)\s*\d+)?\]")


# the modules that carry buses (the FP and geometry datapaths select bits of
# numbers: guard, round and sticky bits, lanes)
BUS_RTL = ("rtl/trv/*.v", "rtl/top/*.v", "rtl/ist/tni_ist.v", "rtl/mem/*.v", "rtl/common/*.v",
           "tb/hdl/*.v")


def literal_slices(root: Path) -> list[str]:
    found = []
    for p in sorted(f for g in BUS_RTL for f in root.glob(g)):
        for i, line in enumerate(p.read_text().splitlines(), 1):
            for m in LITERAL_SLICE.finditer(line.split("//")[0]):
                if m.group(1) not in NOT_BUSES:
                    found.append(f"{p.relative_to(root)}:{i}: {m.group(0)}")
    return found


def test_no_literal_slices_of_a_bus_in_the_rtl():
    """Buses are sliced with the generated offsets (`x[RB_ORG +: RB_ORG_BITS]`),
    never with numbers; memory records with the tni_layout.vh word offsets."""
    found = literal_slices(ROOT)
    assert not found, "slice these with tni_bus*.vh names:\n" + "\n".join(found)


def test_the_slice_check_finds_a_literal_offset(tmp_path):
    (tmp_path / "rtl" / "trv").mkdir(parents=True)
    (tmp_path / "rtl" / "trv" / "x.v").write_text("wire [1:0] st = tok_a[33 +: 2];  // [7:0] here is fine\n")
    assert literal_slices(tmp_path) == ["rtl/trv/x.v:1: tok_a[33 +: 2]"]
