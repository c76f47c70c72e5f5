# SPDX-License-Identifier: MIT
"""The scoreboard: the RTL's hits and step traces against the golden model, in
memory that does not grow with the frame.

The bench (tb/hdl/tb_tni.v) writes hits and step traces as binary layout records
(model/layout.py HIT and TRACE).  The step traces never touch the disk: the
simulator writes them into a named pipe and `TraceChecker` compares them block by
block as they arrive.  The golden model's answers come from `ModelChunks`, which
traces the rays in their send order, a chunk at a time, in a background process
that keeps ahead of the simulator; a chunk's expected steps are dropped as soon as
every one of its rays has been traced in full.  Memory is then bounded by the
chunk size and the rays in flight, not by the frame; what grows with the frame
are only per-ray arrays (a few tens of bytes per ray).

Every verdict is the one a whole-frame comparison gives: each hit field bit for
bit, each ray answered exactly once, and each ray's steps in order (the first
difference named: ray, step, cycle, expected and actual record).
"""
from __future__ import annotations

import os
import threading
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from model import fp
from model.fp import Format
from model.layout import HIT, MARK, NULL, TRACE
from model.traverse import ARCHS, KIND_NAMES, Result

CHUNK_RAYS = 8192            # rays per model chunk (send order)
BLOCK_RECORDS = 1 << 20      # trace records compared at a time
AHEAD = 2                    # model chunks computed ahead of the one the trace needs

# columns of a trace block: the TRACE record's fields in this order
TRACE_COLS = ("ray", "kind", "node", "hits", "action", "next", "npop", "cycle")
STEP = slice(1, 7)           # the columns a step is compared on
HIT_COLS = ("ray_id", "hit", "prim_id", "t", "u", "v")


def _field(words: np.ndarray, rec, name: str) -> np.ndarray:
    f = rec.field(name)
    return ((words[:, f.word].astype(np.int64) >> f.lsb) & ((1 << f.width) - 1))


def record_columns(words: np.ndarray, rec, cols) -> np.ndarray:
    """(m, rec.words) uint32 records -> (m, len(cols)) int64 raw field bits."""
    return np.stack([_field(words, rec, c) for c in cols], axis=1) if len(words) else \
        np.zeros((0, len(cols)), dtype=np.int64)


def split_runs(words: np.ndarray) -> list[tuple[bool, np.ndarray]]:
    """Cut a block of records at the MARK records: [(starts_a_run, records), ...];
    records before the first mark come first, with starts_a_run False."""
    mark = np.nonzero((words == MARK).all(axis=1))[0]
    if len(mark) == 0:
        return [(False, words)]
    out = [(False, words[:mark[0]])] if mark[0] else []
    ends = np.concatenate([mark[1:], [len(words)]])
    return out + [(True, words[m + 1:e]) for m, e in zip(mark, ends)]


def read_hits(path) -> np.ndarray:
    """The hits of the last run in a bench hit file -> (m, 6) int64 [id, hit, prim, t, u, v]."""
    words = np.fromfile(path, dtype="<u4")
    if len(words) % HIT.words:
        raise ValueError(f"{path}: {len(words) * 4} bytes is not a whole number of "
                         f"{HIT.bytes}-byte hit records")
    runs = split_runs(words.reshape(-1, HIT.words))
    if not runs[-1][0]:
        raise ValueError(f"{path}: no start record: the run did not start")
    return record_columns(runs[-1][1], HIT, HIT_COLS)


# ------------------------------------------------------------- the model side

_JOB = None   # ModelChunks._job of the run whose chunks the background process computes


def _chunk_job(ids: np.ndarray) -> Result:
    arch, scene, rays, num, depth, trace = _JOB
    return ARCHS[arch](scene, rays.subset(ids), num, depth, trace, None)


class ModelChunks:
    """The golden model's answers for one run's rays, chunk by chunk in send order.

    ``full``: a Result the caller already has (with a trace if steps are checked),
    used as one chunk.  Otherwise chunk c holds the rays sent c*chunk .. (c+1)*chunk-1;
    with more than one chunk a background process computes them ahead of the
    trace.  Hits and counters of every chunk are kept (per-ray arrays); steps only
    while the checker needs them."""

    def __init__(self, n: int, order, *, trace: bool, job: tuple | None = None,
                 full: Result | None = None, chunk: int = CHUNK_RAYS):
        """job: (arch, scene, rays, numerics, stack_depth) to compute the chunks from."""
        if (job is None) == (full is None):
            raise ValueError("ModelChunks needs exactly one of job and full")
        self.n, self.trace = n, trace
        self.order = np.asarray(order, dtype=np.int64)
        self.chunk = max(1, n) if full is not None else max(1, int(chunk))
        self.nchunks = max(1, -(-n // self.chunk))
        self.pos = np.empty(n, dtype=np.int64)
        self.pos[self.order] = np.arange(n)
        self.full = full
        self.hit = np.zeros(n, dtype=bool)
        self.prim = np.full(n, -1, dtype=np.int64)
        self.t, self.u, self.v = np.zeros(n), np.zeros(n), np.zeros(n)
        self.counters: dict = {}
        self.taken = np.zeros(self.nchunks, dtype=bool)   # hits and counters stored
        self.steps = np.zeros(n, dtype=np.int64)          # model steps per ray
        self._job = None if job is None else (*job, trace)
        self._pool = None
        self._pending: dict = {}
        self.max_open = 0

    def ids(self, c: int) -> np.ndarray:
        return np.sort(self.order[c * self.chunk:(c + 1) * self.chunk])

    def chunk_of(self, rays: np.ndarray) -> np.ndarray:
        return self.pos[rays] // self.chunk

    def start(self):
        """Start computing the first chunks (call before any thread is started:
        the background process is forked here)."""
        global _JOB
        if self.full is not None or self.nchunks == 1:
            return
        _JOB = self._job
        import multiprocessing as mp
        self._pool = ProcessPoolExecutor(1, mp_context=mp.get_context("fork"))
        if self.trace:
            self.prefetch(0)
        else:                       # hits only: small results, compute them all now
            for c in range(self.nchunks):
                self._pending[c] = self._pool.submit(_chunk_job, self.ids(c))

    def prefetch(self, c: int):
        if self._pool is None:
            return
        for k in range(c, min(c + AHEAD + 1, self.nchunks)):
            if k not in self._pending and not self.taken[k]:
                self._pending[k] = self._pool.submit(_chunk_job, self.ids(k))

    def get(self, c: int) -> tuple[np.ndarray, np.ndarray | None]:
        """(ray ids, expected steps) of chunk c; the steps as (m, 6) uint32 columns
        kind, node, hits, action, next, npop, sorted by ray and step."""
        ids = self.ids(c)
        if self.full is not None:
            r = self.full
            if self.trace and r.trace is None:
                raise ValueError("steps are checked, but the model given ran without trace=True")
        elif c in self._pending:
            r = self._pending.pop(c).result()
        else:
            arch, scene, rays, num, depth, trace = self._job
            r = ARCHS[arch](scene, rays.subset(ids), num, depth, trace, None)
        self.prefetch(c + 1)
        if not self.taken[c]:
            self.hit[ids], self.prim[ids] = r.hit, r.prim
            self.t[ids], self.u[ids], self.v[ids] = r.t, r.u, r.v
            for k, v in r.counters.items():
                self.counters[k] = self.counters.get(k, 0) + v
            self.taken[c] = True
        if r.trace is None:
            return ids, None
        tr = r.trace
        local = tr["ray"].astype(np.int64)
        if self.full is None:
            local_ids = ids[local]
        else:
            local_ids = local
        self.steps[ids] = np.bincount(np.searchsorted(ids, local_ids), minlength=len(ids))
        exp = np.stack([tr["kind"].astype(np.int64), tr["node"].astype(np.int64) & 0xFFFFFFFF,
                        tr["hits"].astype(np.int64) & 0xFF, tr["action"].astype(np.int64) & 0xFF,
                        tr["next"].astype(np.int64) & 0xFFFFFFFF, tr["npop"].astype(np.int64)],
                       axis=1).astype(np.uint32)
        return ids, exp

    def finish(self):
        """Every chunk's hits and counters (those the trace never asked for too)."""
        for c in range(self.nchunks):
            if not self.taken[c]:
                self.get(c)
        self.close()

    def close(self):
        if self._pool is not None:
            for f in self._pending.values():
                f.cancel()
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
            self._pending.clear()

    def result(self, keep_trace: bool = False) -> Result:
        tr = self.full.trace if (keep_trace and self.full is not None) else None
        return Result(self.hit, self.prim, self.t, self.u, self.v, dict(self.counters), tr)


# ------------------------------------------------------------- the step traces

def fmt_step(r) -> str:
    kind = KIND_NAMES.get(int(r[0]), str(r[0]))
    nx = "-" if int(r[4]) in (NULL, -1) else int(r[4])
    return f"{kind} node {int(r[1])} hits {int(r[2])} action {int(r[3]):#04x} next {nx} npop {int(r[5])}"


class TraceChecker:
    """Each ray's traced steps against the model's, in order, as blocks of records
    arrive in the RTL's output order (rays interleaved).  `feed` takes (m, 8) int64
    columns TRACE_COLS; `restart` begins a new run (a reset mid-frame);
    `finish` returns (rays with a wrong, missing or extra step, messages)."""

    def __init__(self, models: ModelChunks, limit: int = 10, started: bool = False):
        """started: the records need no start record (whole arrays, not a stream)."""
        self.models = models
        self.limit = limit
        self.restart()
        self.started = started

    def restart(self):
        n = self.models.n
        self.started = True
        self.cursor = np.zeros(n, dtype=np.int64)        # steps traced so far
        self.ecount = np.full(n, -1, dtype=np.int64)     # steps the model has (-1: not loaded)
        self.ebase = np.zeros(n, dtype=np.int64)         # first step's row in its chunk
        self.bad = np.zeros(n, dtype=bool)
        self.last_cycle = np.full(n, -1, dtype=np.int64)
        self.detail: dict = {}                           # ray -> (step, cycle, got)
        self.exp: dict = {}                              # open chunk -> expected steps
        self.remaining: dict = {}                        # open chunk -> rays not complete
        self.loaded = np.zeros(self.models.nchunks, dtype=bool)
        self.unknown: list = []
        self.records = 0

    def _load(self, c: int):
        ids, exp = self.models.get(c)
        steps = self.models.steps[ids]
        self.ecount[ids] = steps
        self.ebase[ids] = np.concatenate([[0], np.cumsum(steps)[:-1]])
        self.exp[c] = exp
        self.remaining[c] = int(np.count_nonzero(self.cursor[ids] < steps))
        self.loaded[c] = True
        self.models.max_open = max(self.models.max_open, len(self.exp))

    def _release(self, c: int):
        if self.remaining.get(c) == 0 and c in self.exp:
            del self.exp[c]

    def _note(self, rows: np.ndarray, rays: np.ndarray, k: np.ndarray, cols: np.ndarray):
        """Remember the first wrong step of the first `limit` bad rays, in stream order."""
        if len(self.detail) >= self.limit:
            return
        for i in np.argsort(rows, kind="stable"):
            r = int(rays[i])
            if r not in self.detail:
                self.detail[r] = (int(k[i]), int(cols[i, 7]), cols[i, STEP].copy())
                if len(self.detail) >= self.limit:
                    return

    def feed(self, cols: np.ndarray):
        if len(cols) == 0:
            return
        self.records += len(cols)
        n = self.models.n
        ray = cols[:, 0]
        out = ray >= n
        if out.any():
            self.unknown.extend(np.unique(ray[out])[:5].tolist())
            cols = cols[~out]
            ray = cols[:, 0]
            if len(cols) == 0:
                return
        m = len(cols)
        o = np.argsort(ray, kind="stable")
        rs = ray[o]
        starts = np.concatenate([[0], np.nonzero(rs[1:] != rs[:-1])[0] + 1])
        ends = np.concatenate([starts[1:], [m]])
        rank = np.empty(m, dtype=np.int64)
        rank[o] = np.arange(m) - np.repeat(starts, ends - starts)
        ch = self.models.chunk_of(ray)
        for c in np.unique(ch):
            if not self.loaded[c]:
                self._load(int(c))
        k = self.cursor[ray] + rank                      # step index of each record
        uniq = rs[starts]
        before = self.cursor[uniq].copy()
        self.cursor[uniq] += ends - starts
        self.last_cycle[uniq] = cols[o[ends - 1], 7]
        wrong = k >= self.ecount[ray]                    # extra steps
        for c in np.unique(ch[~wrong]):
            sel = np.nonzero(~wrong & (ch == c))[0]
            e = self.exp[int(c)][self.ebase[ray[sel]] + k[sel]]
            wrong[sel[(e != cols[sel, STEP]).any(axis=1)]] = True
        if wrong.any():
            d = np.nonzero(wrong)[0]                     # in stream order
            self.bad[ray[d]] = True
            self._note(d, ray[d], k[d], cols[d])
        # rays whose last expected step arrived: their chunk may close
        ecu = self.ecount[uniq]
        done = (before < ecu) & (self.cursor[uniq] >= ecu)
        if done.any():
            cc, cnt = np.unique(self.models.chunk_of(uniq[done]), return_counts=True)
            for c, k_ in zip(cc.tolist(), cnt.tolist()):
                self.remaining[c] -= k_
                self._release(c)

    def finish(self) -> tuple[int, list[str], np.ndarray]:
        for c in range(self.models.nchunks):
            if not self.loaded[c]:
                self._load(c)
        bad = self.bad | (self.cursor != self.ecount)
        msgs = []
        if not self.started:
            msgs.append("the step trace has no start record: the run did not start")
        if self.unknown:
            msgs.append(f"RTL traced ray ids {self.unknown} outside 0..{self.models.n - 1}")
        shown = list(self.detail) + [int(r) for r in np.nonzero(bad)[0][:self.limit]
                                     if int(r) not in self.detail]
        for r in shown[:self.limit]:
            c = int(self.models.chunk_of(np.array([r]))[0])
            e_n, g_n = int(self.ecount[r]), int(self.cursor[r])
            if r in self.detail:
                k, cyc, got = self.detail[r]
            else:                           # too few steps: the first one missing
                k, cyc, got = g_n, int(self.last_cycle[r]), None
            if k < e_n and c not in self.exp:   # chunk closed: recompute for the message
                self.exp[c] = self.models.get(c)[1]
            want = self.exp[c][self.ebase[r] + k] if k < e_n else None
            msgs.append(f"ray {r} step {k} cycle {cyc}: expected "
                        f"{fmt_step(want) if want is not None else 'no step'}, got "
                        f"{fmt_step(got) if got is not None else 'no step'} "
                        f"({e_n} steps expected, {g_n} traced)")
        nbad = int(bad.sum()) + (0 if self.started else 1) + (1 if self.unknown else 0)
        return nbad, msgs, np.nonzero(bad)[0]


def stream_trace(fd: int, checker: TraceChecker, block_records: int = BLOCK_RECORDS):
    """Read TRACE records from a pipe (or file) descriptor until EOF, in blocks,
    feeding the checker.  Returns the error that stopped the comparison, if any;
    the stream is drained to the end either way, so the simulator never blocks."""
    rec_bytes = TRACE.bytes
    buf = bytearray(max(1, block_records) * rec_bytes)
    view = memoryview(buf)
    fill = 0
    error = None

    def process(nbytes):
        words = np.frombuffer(buf, dtype="<u4", count=nbytes // 4).reshape(-1, TRACE.words)
        for starts, w in split_runs(words):
            if starts:
                checker.restart()
            checker.feed(record_columns(w, TRACE, TRACE_COLS))

    with os.fdopen(fd, "rb", buffering=0) as f:
        while True:
            k = f.readinto(view[fill:])
            if k:
                fill += k
            if fill == len(buf) or (not k and fill):
                whole = fill - fill % rec_bytes
                if error is None:
                    try:
                        process(whole)
                    except Exception as e:      # keep draining: the simulator must not block
                        error = e
                buf[:fill - whole] = buf[whole:fill]
                fill -= whole
            if not k:
                break
    if fill and error is None:
        error = ValueError(f"the step trace ends inside a record ({fill} bytes left over)")
    return error


class PipeReader:
    """A named pipe the simulator writes step traces into, read by a thread.

    The pipe is opened at both ends here before the simulator starts (a
    keep-alive writer), so the reader neither blocks on open nor sees an early
    EOF; `close` drops the keep-alive once the simulator has exited."""

    def __init__(self, path, checker: TraceChecker, block_records: int = BLOCK_RECORDS):
        self.path = path
        if os.path.exists(path):
            os.unlink(path)
        os.mkfifo(path)
        self._r = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        self._w = os.open(path, os.O_WRONLY)
        os.set_blocking(self._r, True)
        try:
            import fcntl
            fcntl.fcntl(self._r, 1031, 1 << 20)     # F_SETPIPE_SZ: fewer, larger reads
        except OSError:
            pass
        self.error = None
        self._t = threading.Thread(target=self._run, args=(checker, block_records), daemon=True)
        self._t.start()

    def _run(self, checker, block_records):
        try:
            self.error = stream_trace(self._r, checker, block_records)
        except Exception as e:                      # pragma: no cover - reported by close()
            self.error = e

    def close(self):
        if self._w is not None:
            os.close(self._w)
            self._w = None
        self._t.join()
        os.unlink(self.path)
        if self.error is not None:
            raise self.error


# ------------------------------------------------------------- the hits

def check_hits(models: ModelChunks, hits: np.ndarray, fmt: Format, limit: int = 10):
    """hits: (m, 6) [id, hit, prim, t, u, v] raw bits in output order.  Returns
    (the rays with a wrong, missing or duplicated answer, messages, (n, 6) first
    answer of each ray)."""
    n = models.n
    msgs = []
    ids = hits[:, 0].astype(np.int64)
    if (ids < 0).any() or (ids >= n).any():
        raise AssertionError(f"RTL answered ray ids outside 0..{n - 1}")
    seen = np.bincount(ids, minlength=n)
    dup, lost = np.nonzero(seen > 1)[0], np.nonzero(seen == 0)[0]
    if len(dup) or len(lost):
        msgs.append(f"every ray must come out exactly once: {len(dup)} answered more than once "
                    f"(first {dup[:5].tolist()}), {len(lost)} never (first {lost[:5].tolist()})")
    first = np.full(n, -1, dtype=np.int64)
    first[ids[::-1]] = np.arange(len(ids))[::-1]
    h = np.zeros((n, 6), dtype=np.uint64)
    h[first >= 0] = hits[first[first >= 0]].astype(np.uint64)
    h[first < 0, 1:] = np.uint64(0xDEADBEEF)
    want = np.stack([models.hit.astype(np.uint64),
                     np.where(models.hit, models.prim, NULL).astype(np.int64).astype(np.uint64),
                     fp.encode(models.t, fmt).astype(np.uint64),
                     fp.encode(models.u, fmt).astype(np.uint64),
                     fp.encode(models.v, fmt).astype(np.uint64)], axis=1)
    got = h[:, 1:6]
    bad = np.nonzero((want != got).any(axis=1) | (seen != 1))[0]
    for r in bad[:limit]:
        msgs.append(f"hit of ray {r}: expected [hit prim t u v] = {[hex(int(x)) for x in want[r]]} "
                    f"got {[hex(int(x)) for x in got[r]]}")
    return bad, msgs, h


def compare(model: Result, hits: np.ndarray, trace: np.ndarray | None, fmt: Format, n: int,
            limit: int = 10, block: int = BLOCK_RECORDS):
    """Whole arrays in: hits (m, 6) [id, hit, prim, t, u, v] bits, trace (m, 8)
    TRACE_COLS in output order; the same checks as a streamed run, fed ``block``
    records at a time.  Returns (hit mismatches, trace mismatches, messages)."""
    models = ModelChunks(n, np.arange(n), trace=trace is not None, full=model)
    chk = TraceChecker(models, limit, started=True) if trace is not None else None
    for lo in range(0, 0 if trace is None else len(trace), max(1, block)):
        chk.feed(np.asarray(trace[lo:lo + block], dtype=np.int64))
    tb_, msgs = 0, []
    if chk is not None:
        tb_, msgs, _ = chk.finish()
    models.finish()
    hbad, hmsgs, _ = check_hits(models, hits, fmt, limit)
    return len(hbad), tb_, hmsgs + msgs
