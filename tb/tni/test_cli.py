# SPDX-License-Identifier: MIT
"""The README and the command line agree: every `make sim` variable and every
`python -m tb.tni.main` flag the README names is run here, as written, on a tiny
scene, and `make model-sim` too (`make layout` is checked by the layout test,
`make synth` by tb/test_synth.py; `make bench` and `make lint` are long runs)."""
from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest

from model.cli import TRI_TESTS, tri_test
from tb.common import sim
from tb.tni.flags import BUILD_FLAGS, add_build_args, build_kwargs
from tb.tni.host import RtlConfig

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()


def _documented():
    """Make variables and main.py flags named in the command spans of the README's
    "Two commands" section (where make sim's options are documented)."""
    text = README[README.index("## Two commands"):README.index("## Layout")]
    spans = re.findall(r"`([^`]*)`", text.replace("\n", " "))
    variables = {v for s in spans if s.startswith(("make sim", "make model-sim"))
                 for v in re.findall(r"\b([A-Z][A-Z_]+)=", s)}
    flags = {f for s in spans if s.startswith(("--", "python -m tb.tni.main", "make sim"))
             for f in re.findall(r"(--[a-z][a-z-]+)", s)}
    return variables, flags


def _make(target, tmp, **var):
    cmd = ["make", "-s", target] + [f"{k}={v}" for k, v in var.items()]
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, " ".join(cmd) + "\n" + p.stdout[-3000:] + p.stderr[-3000:]
    return p


# the runs below, and what each covers
# 24x16: two blocks of policy.CORE_BLOCK rays, one a core
MAKE_A = dict(SCENE="scenes/default.toml", RES="24x16", ARCH="single", FORMAT="5/10",
              BOX_FORMAT="8/15", STORAGE="packed", STACK_DEPTH=8, N_TRV=2, N_IST=1, SIM="verilator", CORES=2,
              BVH="spatial=0.5,pass_cost=1,drop_degenerate=1",
              SIM_ARGS="--slots 16 --tri-test watertight --dram-latency 20 --dram-jitter 5 "
                       "--stall 10 --fronts 3")
# MAIN_B is test_box_format_apart[box-8-15-tri-5-10-wt-single]'s build (no Verilator
# compile of its own)
MAIN_B = ["--res", "8x8", "--arch", "single", "--format", "5/10", "--box-format", "8/15", "--n-trv", "2",
          "--slots", "16", "--tri-test", "wt", "--no-trace", "--only", "primary"]
MAKE_C = dict(SIM="icarus", RES="4x2", N_TRV=1, STACK_DEPTH=2, SIM_ARGS="--slots 4",
              STORAGE="quantized", BOX_QUANT=6, DRAM="lpddr3")


def test_every_documented_option_is_run():
    variables, flags = _documented()
    assert {"SCENE", "RES", "ARCH", "SIM"} <= variables and "--tri-test" in flags, \
        "the README no longer names make sim's options"
    covered_vars = set(MAKE_A) | set(MAKE_C) | {"OUT", "VERBOSE"}
    covered_flags = set(re.findall(r"--[a-z-]+", " ".join(
        [MAKE_A["SIM_ARGS"], MAKE_C["SIM_ARGS"], *MAIN_B]))) | {"--help"}
    assert variables <= covered_vars, f"documented but not run here: {variables - covered_vars}"
    assert flags <= covered_flags, f"documented but not run here: {flags - covered_flags}"


def test_tri_test_names():
    assert {tri_test(k) for k in ("mt", "wt", "watertight", "Moller-Trumbore")} == set(TRI_TESTS.values())


@pytest.mark.skipif(not sim.have("verilator"), reason="verilator not available")
def test_make_sim_options(tmp_path):
    a = tmp_path / "a"
    p = _make("sim", tmp_path, OUT=a, **MAKE_A)
    rep = json.loads((a / "report.json").read_text())
    assert rep["mismatches"] == 0 and rep["trace_checked"]
    assert rep["config"]["format"] == "5/10" and rep["config"]["tri_test"] == "wt"
    assert rep["config"]["box_format"] == "8/15" and rep["config"]["storage"] == "packed"
    assert rep["config"]["slots"] == 16 and rep["config"]["dram_latency"] == 20
    assert rep["config"]["stall_pct"] == 10 and rep["arch"] == "single"
    assert rep["config"]["cores"] == 2 and rep["l2_hit_rate"] is not None
    assert rep["config"]["fronts"] == 3
    assert rep["config"]["bvh"] == ("leaves <= 4, SAH leaves, pass cost 1, spatial splits up to "
                                    "0.5x more references, zero-area dropped")
    # the simulator's own banners stay out of the way unless VERBOSE=1
    assert "cocotb" not in p.stdout + p.stderr
    b = tmp_path / "b"
    env = dict(os.environ, PYTHONPATH=str(ROOT), VERBOSE="1")
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", *MAIN_B, "--out", str(b)], cwd=ROOT,
                       env=env, capture_output=True, text=True, timeout=1800)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "cocotb" in p.stdout + p.stderr
    rep = json.loads((b / "report.json").read_text())
    assert rep["config"]["rtl_kinds"] == ["primary"] and not rep["trace_checked"]
    assert rep["mismatches"] == 0
    p = subprocess.run([sys.executable, "-m", "tb.tni.main", "--help"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "--tri-test" in p.stdout


@pytest.mark.skipif(not sim.have("icarus"), reason="icarus not available")
def test_make_sim_icarus(tmp_path):
    c = tmp_path / "c"
    _make("sim", tmp_path, OUT=c, **MAKE_C)
    rep = json.loads((c / "report.json").read_text())
    assert rep["backend"] == "rtl-icarus" and rep["mismatches"] == 0 and rep["trace_checked"]
    assert rep["config"]["storage"] == "quantized" and rep["config"]["box_quant"] == 6
    # the LPDDR3 model: every line the unit read was a row hit, miss or empty
    assert rep["config"]["dram"].startswith("lpddr3:") and rep["dram_rows"]["row_empties"] > 0
    assert sum(rep["dram_rows"].values()) * 64 == rep["dram_bytes"]


def test_make_model_sim(tmp_path):
    d = tmp_path / "d"
    _make("model-sim", tmp_path, OUT=d, RES="8x8", ARCH="single")
    assert json.loads((d / "report.json").read_text())["backend"] == "model"
    assert (d / "hits.npz").exists() and (d / "image.png").exists()


def test_build_flags_are_rtl_config():
    """make sim's and bench/rtl_frame.py's build flags (tb/tni/flags.py) default to
    RtlConfig's fields, set the fields they name, and refuse a bad value with one line."""
    names = {f.name for f in fields(RtlConfig)}
    assert {fl for _, fs, _ in BUILD_FLAGS for fl in fs} <= names
    ap = argparse.ArgumentParser()
    add_build_args(ap)
    assert RtlConfig(**build_kwargs(ap.parse_args([]))) == RtlConfig()
    c = RtlConfig(**build_kwargs(ap.parse_args(["--l1-ways", "8", "--stall", "7", "--mem-outst", "16",
                                                "--tri-test", "wt", "--ist-stages", "35", "--l2-sets", "256"])))
    assert (c.l1t_ways, c.l1i_ways, c.src_stall_pct, c.sink_stall_pct, c.mem_outst) == (8, 8, 7, 7, 16)
    assert c.ist_stages == 35 and c.l2_sets == 256 and RtlConfig(**build_kwargs(ap.parse_args(["--tri-test", "wt"]))).ist_stages \
        == sim.ist_stages_default(True)
    # a subset: the tool's own option of a build flag's name is not read as that flag
    sub = argparse.ArgumentParser()
    sub.add_argument("--cores", default="1,2,4")
    add_build_args(sub, only=("--l2-ways",))
    assert build_kwargs(sub.parse_args(["--l2-ways", "4"])) == {"l2_ways": 4}
    for bad in (["--n-trv", "four"], ["--mem-ist-first", "2"], ["--dram", "ddr9"]):
        with pytest.raises(SystemExit):
            ap.parse_args(bad)
    for tool, flag, param in (("rtl_frame", "--mem-outst", "MEM_OUTST"), ("table2", "--l2-sets", "L2_SETS")):
        p = subprocess.run([sys.executable, f"bench/{tool}.py", flag, "24", "--scenes", "car"],
                           cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert p.returncode != 0 and p.stderr.strip().count("\n") == 0 and param in p.stderr, p.stderr
