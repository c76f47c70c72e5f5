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
    org: np.ndarray    # (n, 3) format values
    dir: np.ndarray    # (n, 3)
    inv: np.ndarray    # (n, 3) RNE(1/dir), +-inf for +-0
    tmin: np.ndarray   # (n,)
    tmax: np.ndarray   # (n,)
    kind: np.ndarray   # (n,) CLOSEST or ANY
    k: np.ndarray      # (n, 3) watertight axis permutation
    shear: np.ndarray  # (n, 3) watertight shear constants

    def __len__(self) -> int:
        return len(self.tmin)

    def subset(self, idx) -> "Rays":
        return Rays(*(getattr(self, f)[idx] for f in self.__dataclass_fields__))

    @staticmethod
    def concat(parts: list["Rays"]) -> "Rays":
        return Rays(*(np.concatenate([getattr(p, f) for p in parts])
                      for f in Rays.__dataclass_fields__))


def make_rays(org, dirn, tmin=0.0, tmax=np.inf, kind=CLOSEST, fmt: Format | None = fp.FP32) -> Rays:
    """Round origins, directions and bounds into the format; derive 1/d and shear.
    fmt None: float64 as given, unrounded (the rays the FP64 reference traces)."""
    q = (lambda x: x) if fmt is None else (lambda x: fp.quantize(x, fmt))
    org = q(np.asarray(org, dtype=np.float64).reshape(-1, 3))
    dirn = q(np.asarray(dirn, dtype=np.float64).reshape(-1, 3))
    n = len(org)
    tmin = q(np.broadcast_to(np.asarray(tmin, dtype=np.float64), (n,)).copy())
    tmax = q(np.broadcast_to(np.asarray(tmax, dtype=np.float64), (n,)).copy())
    kind = np.broadcast_to(np.asarray(kind, dtype=np.int8), (n,)).copy()
    with np.errstate(all="ignore"):
        inv = 1.0 / dirn if fmt is None else fp.rcp(dirn, fmt)
    k, shear = shear_constants(dirn, fmt)
    return Rays(org, dirn, inv, tmin, tmax, kind, k, shear)


def encode_rays(r: Rays, fmt: Format, ids=None) -> np.ndarray:
    """Rays as layout.RAY records (uint32 words), for the RTL ray source."""
    from .bvh import encode_records
    n = len(r)
    f = {"id": np.arange(n) if ids is None else ids, "kind": r.kind,
         "kx": r.k[:, 0], "ky": r.k[:, 1], "kz": r.k[:, 2], "tmin": r.tmin, "tmax": r.tmax}
    for i, c in enumerate("xyz"):
        f[f"org_{c}"] = r.org[:, i]
        f[f"dir_{c}"] = r.dir[:, i]
        f[f"inv_{c}"] = r.inv[:, i]
        f[f"shear_{c}"] = r.shear[:, i]
    return encode_records(layout.RAY, n, f, fmt)
