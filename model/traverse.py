# SPDX-License-Identifier: MIT
"""Two-AABB and single-pipeline traversal: hits, per-ray step traces, counters.

Both traversers are wavefront style: each round advances every live ray by one
pass of the unit it is in, vectorised over rays.  The rules are those of DESIGN
sections 4 and 5 plus the choices written down in docs/traversal.md; they are the
specification the RTL is checked against step by step.

Shared rules:
* A pop happens at the bottom of the pass that decides it.  A ray sent to the IST
  carries the node it continues with (two-AABB: the inner sibling or the popped
  node; single pipeline: the popped node), so returning from the IST costs no pass.
* Stack entries hold (node, entry distance); a pop skips entries whose entry
  distance is above the ray's current tmax, in the same pass.
* Short stack: a push onto a full stack drops the oldest entry and sets the ray's
  ``overflowed`` flag.  An empty pop with the flag set backtracks with parent
  pointers (DESIGN 4); without it the ray is done.
* Closest hit: a candidate is accepted if ok, t >= tmin and t <= tmax (no hit yet)
  or t < tmax (after a hit, tmax = that hit's t); first in list order wins ties.
  Any hit: the first ok candidate with tmin <= t <= tmax ends the ray.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import fp, layout
from .bvh import Scene, node_bytes
from .geometry import Numerics, accept, ray_box, ray_tri, ray_valid
from .layout import NULL
from .rays import ANY, Rays

# ray states
S_TRV, S_IST, S_SHD, S_LCHD, S_RCHD, S_POST = 0, 1, 2, 3, 4, 5
STATE_NAMES = {S_TRV: "TRV", S_IST: "IST", S_SHD: "SHD", S_LCHD: "LCHD", S_RCHD: "RCHD",
               S_POST: "POST"}

# step kinds in traces
K_TRV, K_BT, K_IST, K_LCHD, K_RCHD, K_POST = 0, 1, 2, 3, 4, 5
KIND_NAMES = {K_TRV: "TRV", K_BT: "TRV-BT", K_IST: "IST", K_LCHD: "LCHD", K_RCHD: "RCHD",
              K_POST: "POST"}

# action bits of a step
A_PUSH = 1       # pushed one entry
A_POP = 2        # popped (npop entries removed, incl. skipped ones)
A_IST = 4        # ray goes to the IST
A_SHD = 8        # ray is done after this step (with A_IST: after the IST job, unless it
                 # continues); the step that ends a ray has A_SHD without A_IST
A_BT = 16        # next pass is a backtrack pass
A_DROP = 32      # the push dropped the oldest entry
A_HIT = 64       # IST step: a hit was accepted

TRACE_DTYPE = np.dtype([("ray", np.int32), ("seq", np.int32), ("kind", np.int8),
                        ("node", np.int32), ("hits", np.int8), ("action", np.int8),
                        ("next", np.int32), ("npop", np.int16)])


@dataclass
class Result:
    hit: np.ndarray      # bool
    prim: np.ndarray     # original primitive id, -1 on a miss
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    counters: dict
    trace: np.ndarray | None = None  # TRACE_DTYPE, sorted by (ray, seq)

    def steps(self, ray: int) -> np.ndarray:
        if self.trace is None:
            raise ValueError("traversal ran without trace=True")
        lo, hi = np.searchsorted(self.trace["ray"], [ray, ray + 1])
        return self.trace[lo:hi]


@dataclass
class _Stack:
    depth: int
    n: int
    node: np.ndarray = field(init=False)
    entry: np.ndarray = field(init=False)
    sp: np.ndarray = field(init=False)
    ovf: np.ndarray = field(init=False)

    def __post_init__(self):
        self.node = np.zeros((self.n, self.depth), dtype=np.int64)
        self.entry = np.zeros((self.n, self.depth))
        self.sp = np.zeros(self.n, dtype=np.int64)
        self.ovf = np.zeros(self.n, dtype=bool)

    def push(self, idx, node, entry):
        """Push for rays idx; returns a bool array: the push dropped the oldest entry."""
        full = self.sp[idx] == self.depth
        f = idx[full]
        if len(f):
            self.node[f, :-1] = self.node[f, 1:]
            self.entry[f, :-1] = self.entry[f, 1:]
            self.sp[f] -= 1
            self.ovf[f] = True
        s = self.sp[idx]
        self.node[idx, s] = node
        self.entry[idx, s] = entry
        self.sp[idx] = s + 1
        return full

    def pop(self, idx, tmax):
        """Pop the topmost entry with entry <= tmax.  Returns (found, node, npop)."""
        sp = self.sp[idx]
        cols = np.arange(self.depth)
        ok = (cols[None, :] < sp[:, None]) & (self.entry[idx] <= tmax[:, None])
        found = ok.any(axis=1)
        j = self.depth - 1 - np.argmax(ok[:, ::-1], axis=1)
        j = np.where(found, j, 0)
        node = np.where(found, self.node[idx, j], -1)
        self.sp[idx] = j
        return found, node, sp - j


class _Tracer:
    def __init__(self, enabled: bool, n: int):
        self.enabled = enabled
        self.parts = []
        self.seq = np.zeros(n, dtype=np.int32)

    def add(self, ray, kind, node, hits, action, nxt, npop=0):
        if not self.enabled:
            return
        rec = np.empty(len(ray), dtype=TRACE_DTYPE)
        rec["ray"] = ray
        rec["seq"] = self.seq[ray]
        self.seq[ray] += 1
        rec["kind"] = kind
        rec["node"] = node
        rec["hits"] = hits
        rec["action"] = action
        rec["next"] = nxt
        rec["npop"] = npop
        self.parts.append(rec)

    def result(self):
        if not self.enabled:
            return None
        if not self.parts:
            return np.zeros(0, dtype=TRACE_DTYPE)
        tr = np.concatenate(self.parts)
        return tr[np.lexsort((tr["seq"], tr["ray"]))]


class _Hits:
    """Per-ray hit record and the intersection-job runner shared by both traversers."""

    def __init__(self, scene: Scene, rays: Rays, num: Numerics, counters: dict):
        n = len(rays)
        self.scene, self.rays, self.num, self.c = scene, rays, num, counters
        self.tmax = rays.tmax.copy()
        self.btmax = rays.btmax.copy()   # tmax rounded up into the box format
        self.has = np.zeros(n, dtype=bool)
        self.idx = np.full(n, -1, dtype=np.int64)
        self.t = np.full(n, np.inf)
        self.u = np.zeros(n)
        self.v = np.zeros(n)
        self.valid = ray_valid(rays.org, rays.dir, rays.tmin, rays.tmax)
        self.anyhit = rays.kind == ANY

    def box(self, idx, bmin, bmax):
        r = self.rays
        hit, entry = ray_box(r.borg_min[idx], r.inv[idx], r.btmin[idx], self.btmax[idx], bmin, bmax,
                             self.num, r.borg_max[idx])
        return hit & self.valid[idx], entry

    def run(self, idx, start, count):
        """One IST job per ray of idx over primitives [start, start + count).

        Returns a bool array: the ray's any-hit ended (it goes to SHD).
        """
        r = self.rays
        if np.any(count < 1):
            raise AssertionError("IST job without primitives")
        tot = int(count.sum())
        ray = np.repeat(idx, count)
        offs = np.cumsum(count) - count
        pos = np.arange(tot) - np.repeat(offs, count)
        prim = np.repeat(start, count) + pos
        tri = self.scene.tris[prim]
        ok, t, u, v = ray_tri(r.org[ray], r.dir[ray], r.k[ray], r.shear[ray],
                              tri[:, 0], tri[:, 1], tri[:, 2], self.num)
        good = accept(ok, t, r.tmin[ray], self.tmax[ray], self.has[ray], self.anyhit[ray])
        any_ = self.anyhit[idx]
        # first good candidate per job (any hit), smallest-t first candidate (closest);
        # pairs are grouped by job and every job has >= 1 primitive, so reduceat works
        big = np.iinfo(np.int64).max
        first_good = np.minimum.reduceat(np.where(good, pos, big), offs)
        tt = np.where(good, t, np.inf)
        tbest = np.minimum.reduceat(tt, offs)
        is_best = good & (tt == np.repeat(tbest, count))
        first_best = np.minimum.reduceat(np.where(is_best, pos, big), offs)
        pick = np.where(any_, first_good, first_best)
        found = pick != big
        # any-hit jobs stop at their first hit: count the tests actually made
        tests = np.where(any_ & found, first_good + 1, count)
        self.c["tri_tests"] += int(tests.sum())
        self.c["ist_jobs"] += len(idx)
        sel = offs[found] + pick[found]
        fi = idx[found]
        self.has[fi] = True
        self.idx[fi] = prim[sel]
        self.t[fi] = t[sel]
        self.u[fi] = u[sel]
        self.v[fi] = v[sel]
        closest = fi[~self.anyhit[fi]]
        self.tmax[closest] = self.t[closest]
        self.btmax[closest] = (self.t[closest] if self.num.bfmt == self.num.fmt
                               else fp.quantize(self.t[closest], self.num.bfmt, fp.RUP))
        return found & any_, found

    def result(self, counters, trace) -> Result:
        prim = np.where(self.has, self.scene.prim_id[np.maximum(self.idx, 0)], -1)
        t = np.where(self.has, self.t, np.inf)
        return Result(self.has.copy(), prim, t, np.where(self.has, self.u, 0.0),
                      np.where(self.has, self.v, 0.0), counters, trace)


COMMON_COUNTERS = ["rays", "trv_passes", "bt_passes", "ist_jobs", "tri_tests", "node_fetches",
                   "node_bytes", "tri_bytes", "pushes", "pops", "stack_drops", "rays_overflowed"]


def _fetch_bytes(c: dict, scene: Scene, arch: str):
    """The bytes the fetches read, in the scene's storage (model/layout.py)."""
    c["node_bytes"] = c["node_fetches"] * node_bytes(scene, arch)
    c["tri_bytes"] = c["tri_tests"] * layout.record_bytes(layout.TRIANGLE, scene.storage,
                                                          scene.fmt.width)


def _setup(scene, rays, num, stack_depth, trace, extra_counters=()):
    """What both traversers start from: numerics, counters, hit state, stack, tracer."""
    if stack_depth < 1:
        raise ValueError(f"stack_depth={stack_depth}: must be >= 1")
    num = num or Numerics(fmt=scene.fmt, box_fmt=scene.box_fmt, box_quant=scene.box_quant)
    if (num.fmt, num.bfmt, num.box_quant) != (scene.fmt, scene.bfmt, scene.box_quant):
        raise ValueError(f"numerics {num.fmt.name} (box {num.bfmt.name}, box_quant {num.box_quant}) "
                         f"do not match the scene's {scene.fmt.name} (box {scene.bfmt.name}, "
                         f"box_quant {scene.box_quant})")
    n = len(rays)
    c = {k: 0 for k in COMMON_COUNTERS[:2] + list(extra_counters) + COMMON_COUNTERS[2:]}
    c["rays"] = n
    return num, c, _Hits(scene, rays, num, c), _Stack(stack_depth, n), _Tracer(trace, n)


def two_aabb(scene: Scene, rays: Rays, num: Numerics | None = None, stack_depth: int = 8,
             trace: bool = False, progress=None) -> Result:
    """The paper's two-AABB traversal (DESIGN section 4) over the two-BVH."""
    num, c, H, st, tr = _setup(scene, rays, num, stack_depth, trace)
    tw = scene.two
    n = len(rays)
    state = np.full(n, S_TRV, dtype=np.int8)
    node = np.zeros(n, dtype=np.int64)
    mode = np.zeros(n, dtype=np.int8)           # 1: backtrack pass at node, from cur
    cur = np.full(n, NULL, dtype=np.int64)
    # continuation after an IST job
    ist_start = np.zeros(n, dtype=np.int64)
    ist_count = np.zeros(n, dtype=np.int64)
    nxt_state = np.zeros(n, dtype=np.int8)
    parent = tw.parent

    while True:
        idx = np.nonzero(state == S_TRV)[0]
        if len(idx):
            nd = node[idx]
            k = len(idx)
            c["node_fetches"] += k
            hb, eb = H.box(np.concatenate([idx, idx]),
                           np.concatenate([tw.lmin[nd], tw.rmin[nd]]),
                           np.concatenate([tw.lmax[nd], tw.rmax[nd]]))
            hl, hr = hb[:k], hb[k:]
            tl, tr_ = eb[:k], eb[k:]
            lleaf = tw.lnum[nd] > 0
            rleaf = tw.rnum[nd] > 0
            lch = tw.lchild[nd]
            rch = tw.rchild[nd]
            left_first = tl <= tr_
            bt = mode[idx] == 1
            act = np.zeros(k, dtype=np.int64)
            new_node = np.full(k, -1, dtype=np.int64)
            new_mode = np.zeros(k, dtype=np.int8)
            new_cur = np.full(k, NULL, dtype=np.int64)
            new_state = np.full(k, S_TRV, dtype=np.int8)
            do_pop = np.zeros(k, dtype=bool)
            go_ist = np.zeros(k, dtype=bool)
            j_start = np.zeros(k, dtype=np.int64)
            j_count = np.zeros(k, dtype=np.int64)

            nb = ~bt
            only_l = nb & hl & ~hr
            only_r = nb & hr & ~hl
            both = nb & hl & hr
            none = nb & ~hl & ~hr
            # one child hit
            for only, ch, leaf, num_ in ((only_l, lch, lleaf, tw.lnum[nd]),
                                         (only_r, rch, rleaf, tw.rnum[nd])):
                m = only & ~leaf
                new_node[m] = ch[m]
                m = only & leaf
                go_ist |= m
                j_start[m] = ch[m]
                j_count[m] = num_[m]
                do_pop |= m
            do_pop |= none
            # both hit
            bi = both & ~lleaf & ~rleaf
            first = np.where(left_first, lch, rch)
            second = np.where(left_first, rch, lch)
            second_e = np.where(left_first, tr_, tl)
            new_node[bi] = first[bi]
            push = bi
            m = both & lleaf & ~rleaf
            go_ist |= m
            j_start[m], j_count[m], new_node[m] = lch[m], tw.lnum[nd][m], rch[m]
            m = both & rleaf & ~lleaf
            go_ist |= m
            j_start[m], j_count[m], new_node[m] = rch[m], tw.rnum[nd][m], lch[m]
            m = both & lleaf & rleaf
            go_ist |= m
            do_pop |= m
            j_start[m] = lch[m]
            j_count[m] = tw.lnum[nd][m] + tw.rnum[nd][m]
            # backtrack pass at p = nd, coming from cur
            if bt.any():
                c["bt_passes"] += int(bt.sum())
                both_inner = ~lleaf & ~rleaf
                sec_hit = np.where(left_first, hr, hl)
                down = bt & both_inner & (first == cur[idx]) & sec_hit
                new_node[down] = second[down]
                climb = bt & ~down
                p = parent[nd]
                top = climb & (p == NULL)
                new_state[top] = S_SHD
                act[top] |= A_SHD
                up = climb & (p != NULL)
                new_node[up] = p[up]
                new_mode[up] = 1
                new_cur[up] = nd[up]
                act[up] |= A_BT
            # stack
            if push.any():
                pi = idx[push]
                drop = st.push(pi, second[push], second_e[push])
                act[push] |= A_PUSH | np.where(drop, A_DROP, 0)
                c["pushes"] += len(pi)
                c["stack_drops"] += int(drop.sum())
            npop = np.zeros(k, dtype=np.int64)
            if do_pop.any():
                pi = idx[do_pop]
                found, pnode, np_ = st.pop(pi, H.btmax[pi])
                npop[do_pop] = np_
                c["pops"] += int(found.sum())
                act[do_pop] |= A_POP
                sub_node = np.where(found, pnode, -1)
                ovf = st.ovf[pi]
                p = parent[nd[do_pop]]
                bt_go = ~found & ovf & (p != NULL)
                done = ~found & ~bt_go
                nn = np.where(bt_go, p, sub_node)
                new_node[do_pop] = nn
                nm = new_mode[do_pop]
                nm[bt_go] = 1
                new_mode[do_pop] = nm
                ncur = new_cur[do_pop]
                ncur[bt_go] = nd[do_pop][bt_go]
                new_cur[do_pop] = ncur
                nst = new_state[do_pop]
                nst[done] = S_SHD
                new_state[do_pop] = nst
                a = act[do_pop]
                a[bt_go] |= A_BT
                a[done] |= A_SHD
                act[do_pop] = a
            act[go_ist] |= A_IST
            kind = np.where(bt, K_BT, K_TRV)
            hits = hl.astype(np.int8) | (hr.astype(np.int8) << 1)
            tr.add(idx, kind, nd, hits, act, new_node, npop)
            # apply
            node[idx] = np.where(new_node >= 0, new_node, node[idx])
            mode[idx] = new_mode
            cur[idx] = new_cur
            nxt_state[idx] = new_state
            state[idx] = np.where(go_ist, S_IST, new_state)
            ist_start[idx] = j_start
            ist_count[idx] = j_count
            c["trv_passes"] += k

        jdx = np.nonzero(state == S_IST)[0]
        if len(jdx):
            ended, found = H.run(jdx, ist_start[jdx], ist_count[jdx])
            ns = np.where(ended, S_SHD, nxt_state[jdx])
            state[jdx] = ns
            act = np.where(ns == S_SHD, A_SHD, 0) | np.where(found, A_HIT, 0)
            act |= np.where(mode[jdx] == 1, A_BT, 0) * (ns != S_SHD)
            tr.add(jdx, K_IST, ist_start[jdx], ist_count[jdx].clip(0, 127), act,
                   np.where(ns == S_SHD, -1, node[jdx]))
        if not len(idx) and not len(jdx):
            break
        if progress:
            progress(int(np.count_nonzero(state == S_SHD)))

    c["rays_overflowed"] = int(st.ovf.sum())
    _fetch_bytes(c, scene, "two")
    return H.result(c, tr.result())


def single_pipeline(scene: Scene, rays: Rays, num: Numerics | None = None,
                    stack_depth: int = 8, trace: bool = False, progress=None,
                    leaf_pop: bool = True) -> Result:
    """The single-pipeline baseline (DESIGN section 5) over the classic BVH.

    A ray passes the pipeline once per state: TRV (fetch node, leaf test; the very
    first pass also tests the root box), LCHD and RCHD (fetch a child, one box test),
    POST (near child first, push far, or pop).  Leaves go to the IST from their TRV
    pass, which pops the node to continue with at its bottom stage; leaf_pop
    False (the paper-style baseline, paper_pipeline()): after the IST job the
    ray makes a POST pass at the leaf, which finds no child hit and pops, with
    the tmax the job left.
    """
    num, c, H, st, tr = _setup(scene, rays, num, stack_depth, trace,
                               ("lchd_passes", "rchd_passes", "post_passes"))
    cb = scene.classic
    n = len(rays)
    state = np.full(n, S_TRV, dtype=np.int8)
    node = np.zeros(n, dtype=np.int64)
    first_pass = np.ones(n, dtype=bool)
    mode = np.zeros(n, dtype=np.int8)
    cur = np.full(n, NULL, dtype=np.int64)
    hl = np.zeros(n, dtype=bool)
    hr = np.zeros(n, dtype=bool)
    tl = np.zeros(n)
    trr = np.zeros(n)
    ist_start = np.zeros(n, dtype=np.int64)
    ist_count = np.zeros(n, dtype=np.int64)
    nxt_state = np.zeros(n, dtype=np.int8)
    parent = cb.parent

    def pop_from(pi, at_node):
        """Pop for rays pi that were last in node at_node; sets node/mode/cur/state."""
        found, pnode, np_ = st.pop(pi, H.btmax[pi])
        c["pops"] += int(found.sum())
        p = parent[at_node]
        bt_go = ~found & st.ovf[pi] & (p != NULL)
        done = ~found & ~bt_go
        node[pi] = np.where(found, pnode, np.where(bt_go, p, node[pi]))
        mode[pi] = np.where(bt_go, 1, 0)
        cur[pi] = np.where(bt_go, at_node, NULL)
        ns = np.where(done, S_SHD, np.where(bt_go, S_LCHD, S_TRV)).astype(np.int8)
        act = A_POP | np.where(bt_go, A_BT, 0) | np.where(done, A_SHD, 0)
        nx = np.where(done, -1, node[pi])
        return ns, act, nx, np_

    while True:
        busy = False
        # TRV: fetch node, leaf test (+ root box on the first pass)
        idx = np.nonzero(state == S_TRV)[0]
        if len(idx):
            busy = True
            nd = node[idx]
            c["trv_passes"] += len(idx)
            c["node_fetches"] += len(idx)
            act = np.zeros(len(idx), dtype=np.int64)
            hits = np.zeros(len(idx), dtype=np.int8)
            miss_root = np.zeros(len(idx), dtype=bool)
            fp_ = first_pass[idx]
            if fp_.any():
                fi = idx[fp_]
                h, _ = H.box(fi, cb.bmin[nd[fp_]], cb.bmax[nd[fp_]])
                hits[fp_] = h
                mr = np.zeros(len(idx), dtype=bool)
                mr[fp_] = ~h
                miss_root = mr
                first_pass[fi] = False
            leaf = (cb.count[nd] > 0) & ~miss_root
            inner = (cb.count[nd] == 0) & ~miss_root
            ns = np.full(len(idx), S_SHD, dtype=np.int8)
            nx = np.full(len(idx), -1, dtype=np.int64)
            npop = np.zeros(len(idx), dtype=np.int64)
            ns[inner] = S_LCHD
            nx[inner] = nd[inner]
            act[miss_root] |= A_SHD
            if leaf.any():
                li = idx[leaf]
                ist_start[li] = cb.child[nd[leaf]]
                ist_count[li] = cb.count[nd[leaf]]
                if leaf_pop:
                    s2, a2, n2, p2 = pop_from(li, nd[leaf])
                    nxt_state[li] = s2
                    act[leaf] |= a2 | A_IST
                    nx[leaf] = n2
                    npop[leaf] = p2
                else:                   # a POST pass here after the job: no child hit, a pop
                    nxt_state[li] = S_POST
                    hl[li] = hr[li] = False
                    mode[li] = 0
                    act[leaf] |= A_IST
                    nx[leaf] = nd[leaf]
                ns[leaf] = S_IST
            tr.add(idx, K_TRV, nd, hits, act, nx, npop)
            state[idx] = ns
        # LCHD / RCHD: one child box each
        for s_, k_, side, hh, tt in ((S_LCHD, K_LCHD, 0, hl, tl), (S_RCHD, K_RCHD, 1, hr, trr)):
            idx = np.nonzero(state == s_)[0]
            if not len(idx):
                continue
            busy = True
            ch = cb.child[node[idx]] + side
            c["node_fetches"] += len(idx)
            c["lchd_passes" if side == 0 else "rchd_passes"] += len(idx)
            h, e = H.box(idx, cb.bmin[ch], cb.bmax[ch])
            hh[idx] = h
            tt[idx] = e
            tr.add(idx, k_, node[idx], h.astype(np.int8), np.where(mode[idx] == 1, A_BT, 0),
                   ch)
            state[idx] = S_RCHD if side == 0 else S_POST
        # POST: decide
        idx = np.nonzero(state == S_POST)[0]
        if len(idx):
            busy = True
            c["post_passes"] += len(idx)
            nd = node[idx]
            lc = cb.child[nd]
            rc = lc + 1
            a_l, a_r = hl[idx], hr[idx]
            near_l = tl[idx] <= trr[idx]
            near = np.where(near_l, lc, rc)
            far = np.where(near_l, rc, lc)
            far_e = np.where(near_l, trr[idx], tl[idx])
            bt = mode[idx] == 1
            c["bt_passes"] += int(bt.sum())
            act = np.zeros(len(idx), dtype=np.int64)
            ns = np.full(len(idx), S_TRV, dtype=np.int8)
            nx = np.full(len(idx), -1, dtype=np.int64)
            npop = np.zeros(len(idx), dtype=np.int64)
            nb = ~bt
            one = nb & (a_l ^ a_r)
            nx[one] = np.where(a_l, lc, rc)[one]
            both = nb & a_l & a_r
            nx[both] = near[both]
            if both.any():
                pi = idx[both]
                drop = st.push(pi, far[both], far_e[both])
                act[both] |= A_PUSH | np.where(drop, A_DROP, 0)
                c["pushes"] += len(pi)
                c["stack_drops"] += int(drop.sum())
            goto = one | both
            node[idx[goto]] = nx[goto]
            mode[idx[goto]] = 0
            none = nb & ~a_l & ~a_r
            if none.any():
                pi = idx[none]
                s2, a2, n2, p2 = pop_from(pi, nd[none])
                ns[none], act[none], nx[none], npop[none] = s2, a2, n2, p2
            if bt.any():
                sec_hit = np.where(near_l, a_r, a_l)
                down = bt & (near == cur[idx]) & sec_hit
                nx[down] = far[down]
                node[idx[down]] = far[down]
                mode[idx[down]] = 0
                climb = bt & ~down
                p = parent[nd]
                top = climb & (p == NULL)
                ns[top] = S_SHD
                act[top] |= A_SHD
                up = climb & (p != NULL)
                ns[up] = S_LCHD
                act[up] |= A_BT
                ui = idx[up]
                cur[ui] = nd[up]
                node[ui] = p[up]
                nx[up] = p[up]
            tr.add(idx, K_POST, nd, (a_l.astype(np.int8) | (a_r.astype(np.int8) << 1)), act,
                   nx, npop)
            state[idx] = ns
        # IST
        jdx = np.nonzero(state == S_IST)[0]
        if len(jdx):
            busy = True
            ended, found = H.run(jdx, ist_start[jdx], ist_count[jdx])
            ns = np.where(ended, S_SHD, nxt_state[jdx])
            state[jdx] = ns
            act = np.where(ns == S_SHD, A_SHD, 0) | np.where(found, A_HIT, 0)
            tr.add(jdx, K_IST, ist_start[jdx], ist_count[jdx].clip(0, 127), act,
                   np.where(ns == S_SHD, -1, node[jdx]))
        if not busy:
            break
        if progress:
            progress(int(np.count_nonzero(state == S_SHD)))

    c["rays_overflowed"] = int(st.ovf.sum())
    _fetch_bytes(c, scene, "single")
    return H.result(c, tr.result())


def paper_pipeline(scene: Scene, rays: Rays, num: Numerics | None = None,
                   stack_depth: int = 8, trace: bool = False, progress=None) -> Result:
    """The paper-style single pipeline (docs/rtl.md): the lean one's passes, but a
    leaf's pop is a POST pass of its own after the IST job (the paper's stack
    operation lives in its last sub-pipeline, section 4.2)."""
    return single_pipeline(scene, rays, num, stack_depth, trace, progress, leaf_pop=False)


ARCHS = {"two": two_aabb, "single": single_pipeline, "paper": paper_pipeline}


CHUNK = 1 << 16  # rays per wavefront: keeps temporaries in cache and off mmap


def merge_results(parts: list[Result]) -> Result:
    counters = {}
    for r in parts:
        for k, v in r.counters.items():
            counters[k] = counters.get(k, 0) + v
    trace = None
    if parts and parts[0].trace is not None:
        off, tr = 0, []
        for r in parts:
            t = r.trace.copy()
            t["ray"] += off
            off += len(r.hit)
            tr.append(t)
        trace = np.concatenate(tr)
    return Result(*(np.concatenate([getattr(r, f) for r in parts])
                    for f in ("hit", "prim", "t", "u", "v")), counters, trace)


_POOL_ARGS = None


def _pool_run(lo_hi):
    arch, scene, rays, num, stack_depth, trace = _POOL_ARGS
    lo, hi = lo_hi
    return ARCHS[arch](scene, rays.subset(slice(lo, hi)), num, stack_depth, trace)


def traverse(arch: str, scene: Scene, rays: Rays, num: Numerics | None = None,
             stack_depth: int = 8, trace: bool = False, progress=None,
             chunk: int = CHUNK, workers: int = 1) -> Result:
    """Trace rays with one architecture's traversal, ``chunk`` rays at a time,
    on ``workers`` processes (fork; the scene is shared copy-on-write)."""
    global _POOL_ARGS
    try:
        fn = ARCHS[arch]
    except KeyError:
        raise ValueError(f"arch={arch!r}: expected one of {sorted(ARCHS)}") from None
    if len(rays) <= chunk:
        return fn(scene, rays, num, stack_depth, trace, progress)
    spans = [(lo, min(lo + chunk, len(rays))) for lo in range(0, len(rays), chunk)]
    parts = []
    if workers > 1:
        import multiprocessing as mp
        _POOL_ARGS = (arch, scene, rays, num, stack_depth, trace)
        try:
            with mp.get_context("fork").Pool(workers) as pool:
                done = 0
                for (lo, hi), r in zip(spans, pool.imap(_pool_run, spans)):
                    parts.append(r)
                    done += hi - lo
                    if progress:
                        progress(done)
        finally:
            _POOL_ARGS = None
    else:
        for lo, hi in spans:
            cb = (lambda d, lo=lo: progress(lo + d)) if progress else None
            parts.append(fn(scene, rays.subset(slice(lo, hi)), num, stack_depth, trace, cb))
    return merge_results(parts)
