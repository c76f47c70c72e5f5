# SPDX-License-Identifier: MIT
"""Bench-wide pytest hooks: with WAVES=1, list every waveform written at the end."""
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
