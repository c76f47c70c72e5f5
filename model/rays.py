# SPDX-License-Identifier: MIT
"""Ray batches as the host hands them to the T&I unit."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import fp, layout
from .fp import Format
from .geometry import shear_constants

CLOSEST = 0
ANY = 1  # shadow rays: any hit ends the ray


@dataclass
class Rays:
    """A batch in both formats: the triangle format's fields (what the IST sees)
    and the box format's (what the ray-AABB test sees), rounded by the host."""
    org: np.ndarray    # (n, 3) triangle-format values
    dir: np.ndarray    # (n, 3)
    inv: np.ndarray    # (n, 3) box format: RNE(1/dir), +-inf for +-0
    tmin: np.ndarray   # (n,)
    tmax: np.ndarray   # (n,)
    kind: np.ndarray   # (n,) CLOSEST or ANY
    k: np.ndarray      # (n, 3) watertight axis permutation
    shear: np.ndarray  # (n, 3) watertight shear constants
    borg_min: np.ndarray  # (n, 3) box format: org rounded up, the min planes' origin
    borg_max: np.ndarray  # (n, 3) box format: org rounded down, the max planes' origin
    btmin: np.ndarray  # (n,) box format: tmin rounded down
    btmax: np.ndarray  # (n,) box format: tmax rounded up

    def __len__(self) -> int:
        return len(self.tmin)

    def subset(self, idx) -> "Rays":
        return Rays(*(getattr(self, f)[idx] for f in self.__dataclass_fields__))

    @staticmethod
    def concat(parts: list["Rays"]) -> "Rays":
        return Rays(*(np.concatenate([getattr(p, f) for p in parts])
                      for f in Rays.__dataclass_fields__))


def make_rays(org, dirn, tmin=0.0, tmax=np.inf, kind=CLOSEST, fmt: Format | None = fp.FP32,
              box_fmt: Format | None = None) -> Rays:
    """Round origins, directions and bounds into the triangle format ``fmt``; derive
    1/d and shear.  The box fields round those values again into ``box_fmt`` (fmt
    when None), each so that the box test's intervals err outward: the origin up
    for the min planes (b - o rounds down) and down for the max planes, tmin down,
    tmax up; 1/d correctly rounded from the triangle-format d.  fmt None: float64
    as given, unrounded (the rays the FP64 reference traces)."""
    q = (lambda x: x) if fmt is None else (lambda x: fp.quantize(x, fmt))
    org = q(np.asarray(org, dtype=np.float64).reshape(-1, 3))
    dirn = q(np.asarray(dirn, dtype=np.float64).reshape(-1, 3))
    n = len(org)
    tmin = q(np.broadcast_to(np.asarray(tmin, dtype=np.float64), (n,)).copy())
    tmax = q(np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,)).copy())
    kind = np.broadcast_to(np.asarray(kind, dtype=np.int8), (n,)).copy()
    bf = fmt if box_fmt is None else box_fmt
    with np.errstate(all="ignore"):
        inv = 1.0 / dirn if fmt is None else fp.rcp(dirn, bf)
    k, shear = shear_constants(dirn, fmt)
    if fmt is None or bf == fmt:
        omin = omax = org
        btmin, btmax = tmin, tmax
    else:
        omin, omax = fp.quantize(org, bf, fp.RUP), fp.quantize(org, bf, fp.RDN)
        btmin, btmax = fp.quantize(tmin, bf, fp.RDN), fp.quantize(tmax, bf, fp.RUP)
    return Rays(org, dirn, inv, tmin, tmax, kind, k, shear, omin, omax, btmin, btmax)


def encode_rays(r: Rays, fmt: Format, ids=None, box_fmt: Format | None = None) -> np.ndarray:
    """Rays as layout.RAY records (uint32 words), for the RTL ray source."""
    from .bvh import encode_records
    n = len(r)
    f = {"id": np.arange(n) if ids is None else ids, "kind": r.kind,
         "kx": r.k[:, 0], "ky": r.k[:, 1], "kz": r.k[:, 2], "tmin": r.tmin, "tmax": r.tmax,
         "btmin": r.btmin, "btmax": r.btmax}
    for i, c in enumerate("xyz"):
        f[f"org_{c}"] = r.org[:, i]
        f[f"dir_{c}"] = r.dir[:, i]
        f[f"inv_{c}"] = r.inv[:, i]
        f[f"shear_{c}"] = r.shear[:, i]
        f[f"borg_min_{c}"] = r.borg_min[:, i]
        f[f"borg_max_{c}"] = r.borg_max[:, i]
    return encode_records(layout.RAY, n, f, fmt, box_fmt)
