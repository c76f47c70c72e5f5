# SPDX-License-Identifier: MIT
"""Bench-wide pytest hooks: the longest benches start first; with WAVES=1, list
every waveform written at the end."""
from __future__ import annotations

import os

from tb.common import sim


def pytest_sessionstart(session):
    if os.environ.get("WAVES") == "1" and not hasattr(session.config, "workerinput"):
        sim.BUILD.mkdir(parents=True, exist_ok=True)
        sim.WAVES_LIST.write_text("")


def pytest_terminal_summary(terminalreporter):
    if os.environ.get("WAVES") == "1" and sim.WAVES_LIST.exists():
        lines = sim.WAVES_LIST.read_text().splitlines()
        if lines:
            terminalreporter.section("waveforms (open with gtkwave)")
            for ln in lines:
                terminalreporter.write_line(ln)


# Whole-unit benches take minutes, unit benches tens of seconds, the model tests
# seconds: start the long ones first, so that make test's two workers do not end
# on one long bench while the other sits idle.
_FIRST = ["tb/tni/", "tb/test_synth.py", "tb/geom/", "tb/fp/", "tb/blocks/"]


def pytest_collection_modifyitems(session, config, items):
    def rank(item):
        path = item.nodeid.split("::")[0]
        return next((i for i, p in enumerate(_FIRST) if path.startswith(p)), len(_FIRST))
    items.sort(key=rank)
