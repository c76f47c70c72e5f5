# SPDX-License-Identifier: MIT
"""Scene files (TOML), mesh loading and the procedural generators.

A scene file names one mesh (a procedural generator or a mesh file), a camera,
the image size, lights and materials.  See scenes/README.md for every key.
Every problem with a scene or mesh raises SceneError with a one-line message that
names the file; the CLI prints it and exits non-zero.
"""
from __future__ import annotations

import glob
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import procedural
from .bvh import Build


# The third-party meshes of ../shared/scenes (test data, never copied here):
# name -> path below that folder (a glob concatenates).
SHARED_SCENES = Path(__file__).resolve().parent.parent.parent / "shared" / "scenes"
SHARED_MESHES = {
    "bunny": "bunny/bunny.ply",
    "sponza": "sponza/*.obj",
    "cornell-original": "cornell-box/CornellBox-Original.obj",
    "cornell-max2obj": "cornell-box/CornellBox.obj",
    "teapot": "teapot/teapot.obj",
    "featuretype": "featuretype/featuretype.STL",
    "counter": "counter/counter.unitsmm.STL",
    "armadillo": "armadillo/armadillo.ply",
    "sibenik": "sibenik/sibenik.obj",
}


class SceneError(Exception):
    """A scene or mesh file that cannot be used; str() is the one-line message."""


def shared_scene_text(name: str, width: int, height: int, lights: int = 0,
                      shared: Path = SHARED_SCENES) -> str:
    """A scene file's text for the third-party mesh ``name`` of SHARED_MESHES under
    ``shared``: the camera placed automatically, ``lights`` lights far above it
    (light i at (1000 (i + 1), 2000, 1500))."""
    if name not in SHARED_MESHES:
        raise SceneError(f"shared mesh {name!r}: unknown (known: {', '.join(sorted(SHARED_MESHES))})")
    text = f'[scene]\nname = "{name}"\n[mesh]\npath = "{Path(shared) / SHARED_MESHES[name]}"\n' \
           f"[image]\nwidth = {width}\nheight = {height}\n"
    for i in range(lights):
        text += "[[light]]\nposition = [%g, %g, %g]\n" % (1e3 * (i + 1), 2e3, 1.5e3)
    return text


def shared_scene_file(name: str, folder: Path, width: int = 64, height: int = 64,
                      lights: int = 1, shared: Path = SHARED_SCENES) -> Path:
    """shared_scene_text of mesh ``name`` written to folder/NAME.toml (SceneError if
    the shared scenes folder is absent or the mesh unknown)."""
    if not Path(shared).is_dir():
        raise SceneError(f"the shared scenes folder {shared} is absent")
    text = shared_scene_text(name, width, height, lights, shared)
    path = Path(folder) / f"{name}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@dataclass
class Camera:
    eye: np.ndarray
    look_at: np.ndarray
    up: np.ndarray
    fov: float  # vertical field of view, degrees


@dataclass
class Light:
    position: np.ndarray
    intensity: float = 1.0


@dataclass
class Material:
    name: str
    color: np.ndarray
    reflect: float = 0.0


@dataclass
class SceneSpec:
    name: str
    source: str
    tris: np.ndarray          # (n, 3, 3) float64
    mat: np.ndarray           # (n,) material index per triangle
    materials: list[Material]
    camera: Camera
    width: int
    height: int
    lights: list[Light] = field(default_factory=list)
    max_depth: int = 0        # reflection bounces
    bvh: Build = field(default_factory=Build)   # how the hierarchy is built ([bvh])

    @property
    def leaf_size(self) -> int:
        return self.bvh.leaf_size

    @property
    def bbox(self):
        v = self.tris.reshape(-1, 3)
        return v.min(axis=0), v.max(axis=0)

    @property
    def diagonal(self) -> float:
        lo, hi = self.bbox
        return float(np.linalg.norm(hi - lo))

    def needs_shadow_rays(self) -> bool:
        return bool(self.lights)

    def needs_reflection_rays(self) -> bool:
        return self.max_depth > 0 and any(m.reflect > 0 for m in self.materials)


# --------------------------------------------------------------- schema checks

_SCHEMA = {
    "scene": {"name": str},
    "mesh": {"generator": str, "path": str, "seed": int, "params": dict, "material": str,
             "scale": (int, float), "translate": list, "rotate_x": (int, float)},
    "camera": {"eye": list, "look_at": list, "up": list, "fov": (int, float)},
    "image": {"width": int, "height": int},
    "light": {"position": list, "intensity": (int, float)},
    "material": {"name": str, "color": list, "reflect": (int, float)},
    "render": {"max_depth": int},
    "bvh": {"leaf_size": int, "pass_cost": (int, float), "spatial": (int, float),
            "drop_degenerate": bool},
}
_ARRAYS = {"light", "material"}


def _type_name(t) -> str:
    if isinstance(t, tuple):
        return "number"
    return {str: "string", int: "integer", list: "array", dict: "table", bool: "boolean"}[t]


def _check_table(where: str, table, section: str, ctx: str):
    if not isinstance(table, dict):
        raise SceneError(f"{where}: [{section}] must be a table")
    spec = _SCHEMA[section]
    for k, v in table.items():
        if k not in spec:
            raise SceneError(f"{where}: unknown key '{k}' in [{ctx}] "
                             f"(expected one of: {', '.join(sorted(spec))})")
        t = spec[k]
        if (isinstance(v, bool) and t is not bool) or not isinstance(v, t):
            tn = _type_name(t)
            raise SceneError(f"{where}: [{ctx}] {k} must be {'an' if tn[0] in 'aeiou' else 'a'} {tn}, "
                             f"got {type(v).__name__} {v!r}")


def _vec3(where: str, ctx: str, key: str, v) -> np.ndarray:
    if (not isinstance(v, list) or len(v) != 3
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise SceneError(f"{where}: [{ctx}] {key} must be an array of 3 numbers, got {v!r}")
    a = np.array(v, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise SceneError(f"{where}: [{ctx}] {key} must be finite, got {v!r}")
    return a


# ---------------------------------------------------------------- mesh loading

def load_obj(path: Path) -> np.ndarray:
    """OBJ positions and faces: v/vt/vn indices, negative (relative) indices, polygons
    fan-triangulated.  Own parser: trimesh 5.2 misreads relative indices."""
    verts = []
    faces = []
    try:
        text = path.read_text(errors="replace")
    except OSError as e:
        raise SceneError(f"{path}: cannot read: {e.strerror}") from None
    for lineno, line in enumerate(text.splitlines(), 1):
        if not line or line[0] not in "vf":
            continue
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            try:
                verts.append((float(parts[1]), float(parts[2]), float(parts[3])))
            except (IndexError, ValueError):
                raise SceneError(f"{path}:{lineno}: malformed vertex line: {line.strip()[:60]!r}") from None
        elif parts[0] == "f":
            try:
                idx = [int(p.split("/")[0]) for p in parts[1:]]
            except ValueError:
                raise SceneError(f"{path}:{lineno}: malformed face line: {line.strip()[:60]!r}") from None
            if len(idx) < 3:
                raise SceneError(f"{path}:{lineno}: face with fewer than 3 vertices")
            nv = len(verts)
            res = []
            for i in idx:
                j = i - 1 if i > 0 else nv + i
                if i == 0 or not (0 <= j < nv):
                    raise SceneError(f"{path}:{lineno}: face index {i} out of range (1..{nv})")
                res.append(j)
            for k in range(1, len(res) - 1):
                faces.append((res[0], res[k], res[k + 1]))
    if not faces:
        raise SceneError(f"{path}: no triangles")
    v = np.array(verts, dtype=np.float64)
    return v[np.array(faces, dtype=np.int64)]


def load_mesh_file(path: Path) -> np.ndarray:
    if not path.exists():
        raise SceneError(f"{path}: no such file")
    ext = path.suffix.lower()
    if ext == ".obj":
        tris = load_obj(path)
    elif ext in (".ply", ".stl"):
        import trimesh
        try:
            m = trimesh.load(str(path), force="mesh", process=False)
            v = np.asarray(m.vertices, dtype=np.float64)
            f = np.asarray(m.faces, dtype=np.int64)
        except Exception as e:  # trimesh raises many types on bad input
            msg = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise SceneError(f"{path}: cannot parse {ext[1:].upper()} file: {msg}") from None
        if f.ndim != 2 or len(f) == 0 or f.shape[1] != 3:
            raise SceneError(f"{path}: no triangles")
        if f.min() < 0 or f.max() >= len(v):
            raise SceneError(f"{path}: face index out of range")
        tris = v[f]
    else:
        raise SceneError(f"{path}: unknown mesh format '{ext}' (expected .obj, .ply or .stl)")
    bad = ~np.all(np.isfinite(tris.reshape(len(tris), -1)), axis=1)
    if bad.any():
        raise SceneError(f"{path}: {int(bad.sum())} triangles have NaN or infinite vertex "
                         f"coordinates (first: triangle {int(np.argmax(bad))})")
    return tris


def load_mesh(pattern: str, base: Path) -> tuple[np.ndarray, str]:
    p = Path(pattern)
    if not p.is_absolute():
        p = base / p
    if any(ch in pattern for ch in "*?["):
        files = sorted(glob.glob(str(p)))
        if not files:
            raise SceneError(f"{p}: no file matches")
        return np.concatenate([load_mesh_file(Path(f)) for f in files]), str(p)
    return load_mesh_file(p), str(p)


# ---------------------------------------------------------------- scene files

def _rotate_x(tris: np.ndarray, deg: float) -> np.ndarray:
    a = math.radians(deg)
    r = np.array([[1, 0, 0], [0, math.cos(a), -math.sin(a)], [0, math.sin(a), math.cos(a)]])
    return tris @ r.T


def auto_camera(tris: np.ndarray, fov: float = 40.0) -> Camera:
    v = tris.reshape(-1, 3)
    lo, hi = v.min(axis=0), v.max(axis=0)
    c = 0.5 * (lo + hi)
    radius = 0.5 * float(np.linalg.norm(hi - lo))
    d = np.array([0.35, 0.45, 1.0])
    d /= np.linalg.norm(d)
    dist = radius / math.sin(math.radians(fov) / 2) * 0.8  # the mesh fills the frame
    return Camera(c + d * dist, c, np.array([0.0, 1.0, 0.0]), fov)


def load_scene(path, width: int | None = None, height: int | None = None, *,
               max_triangles: int | None = None, limit_reason: str = "") -> SceneSpec:
    """Read and check a scene file, then generate or load its meshes.  With
    max_triangles, a scene with more triangles is refused before any mesh is
    generated or loaded (SceneError naming limit_reason)."""
    path = Path(path)
    where = str(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(f"{where}: no such scene file") from None
    except OSError as e:
        raise SceneError(f"{where}: cannot read: {e.strerror}") from None
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise SceneError(f"{where}: not valid TOML: {e}") from None
    for k in doc:
        if k not in _SCHEMA:
            raise SceneError(f"{where}: unknown section [{k}] "
                             f"(expected one of: {', '.join(sorted(_SCHEMA))})")
    if isinstance(doc.get("mesh"), list):         # [[mesh]]: several meshes in one scene
        for i, t in enumerate(doc["mesh"]):
            _check_table(where, t, "mesh", f"mesh {i + 1}")
    for k, v in doc.items():
        if k == "mesh" and isinstance(v, list):
            continue
        if k in _ARRAYS:
            if not isinstance(v, list):
                raise SceneError(f"{where}: [[{k}]] must be an array of tables")
            for i, t in enumerate(v):
                _check_table(where, t, k, f"{k} {i + 1}")
        else:
            _check_table(where, v, k, k)
    if max_triangles is not None:
        n = probe_triangles(doc, path)
        if n > max_triangles:
            raise SceneError(f"{where}: {n:,} triangles, more than the {max_triangles:,} "
                             f"{limit_reason or 'allowed'}")
    return _build(doc, path, width, height)


def _meshes(doc: dict, where: str) -> list[dict]:
    mesh = doc.get("mesh")
    if mesh is None or mesh == []:
        raise SceneError(f"{where}: missing [mesh] section")
    return mesh if isinstance(mesh, list) else [mesh]


def _mesh_files(m: dict, base: Path) -> list[Path]:
    p = Path(m["path"])
    if not p.is_absolute():
        p = base / p
    if any(ch in m["path"] for ch in "*?["):
        return [Path(f) for f in sorted(glob.glob(str(p)))]
    return [p]


def _file_triangles(path: Path) -> int:
    """At least how many triangles a mesh file holds, read from its header or by
    counting face lines (no parsing): binary STL and PLY headers give the count,
    OBJ and ASCII STL are counted."""
    try:
        size = path.stat().st_size
        ext = path.suffix.lower()
        with open(path, "rb") as f:
            head = f.read(1 << 16)
            if ext == ".stl" and size >= 84 and not head[:5].lower() == b"solid":
                return int.from_bytes(head[80:84], "little")
            if ext == ".ply":
                end = head.find(b"end_header")
                for line in head[:end].splitlines():
                    w = line.split()
                    if len(w) == 3 and w[0] == b"element" and w[1] == b"face":
                        return int(w[2])
                return 0
            data = head + f.read()
    except (OSError, ValueError):
        return 0                    # the loader reports what is wrong with the file
    if ext == ".stl":
        return data.count(b"endfacet")
    return data.count(b"\nf ") + int(data.startswith(b"f "))


def probe_triangles(doc: dict, path: Path) -> int:
    """The scene's triangle count (a lower bound for polygon meshes), from the
    generators' parameters and the mesh files' headers: nothing is generated or
    parsed, so a scene too large for its use is refused in moments."""
    total = 0
    for m in _meshes(doc, str(path)):
        if "generator" in m:
            count = procedural.COUNTS.get(m["generator"])
            try:
                total += count(seed=m.get("seed", 1), **m.get("params", {})) if count else 0
            except TypeError:
                pass                # unknown parameters: the generator reports them
        elif "path" in m:
            total += sum(_file_triangles(f) for f in _mesh_files(m, path.parent))
    return total


def _mesh(mesh: dict, path: Path, ctx: str):
    """One [mesh] (or [[mesh]] entry): its triangles, material names and source."""
    where = str(path)
    has_gen, has_path = "generator" in mesh, "path" in mesh
    if has_gen == has_path:
        raise SceneError(f"{where}: [{ctx}] needs exactly one of 'generator' or 'path'")
    if has_gen:
        gen = mesh["generator"]
        if gen not in procedural.GENERATORS:
            raise SceneError(f"{where}: unknown generator '{gen}' "
                             f"(expected one of: {', '.join(sorted(procedural.GENERATORS))})")
        params = dict(mesh.get("params", {}))
        try:
            tris, mat_names = procedural.GENERATORS[gen](seed=mesh.get("seed", 1), **params)
        except (TypeError, ValueError) as e:
            raise SceneError(f"{where}: [{ctx}.params] for '{gen}': {e}") from None
        source = f"generator:{gen}"
    else:
        if "params" in mesh or "seed" in mesh:
            raise SceneError(f"{where}: [{ctx}] 'params'/'seed' only apply to a generator")
        tris, source = load_mesh(mesh["path"], path.parent)
        mat_names = np.array([mesh.get("material", "default")] * len(tris), dtype=object)
    if "rotate_x" in mesh:
        tris = _rotate_x(tris, float(mesh["rotate_x"]))
    if "scale" in mesh:
        tris = tris * float(mesh["scale"])
    if "translate" in mesh:
        tris = tris + _vec3(where, ctx, "translate", mesh["translate"])
    return tris, mat_names, source


def _build(doc: dict, path: Path, width, height) -> SceneSpec:
    where = str(path)
    materials = []
    for i, m in enumerate(doc.get("material", [])):
        ctx = f"material {i + 1}"
        if "name" not in m:
            raise SceneError(f"{where}: [{ctx}] needs a name")
        col = _vec3(where, ctx, "color", m.get("color", [0.8, 0.8, 0.8]))
        refl = float(m.get("reflect", 0.0))
        if not 0.0 <= refl <= 1.0:
            raise SceneError(f"{where}: [{ctx}] reflect must be in 0..1, got {refl}")
        materials.append(Material(m["name"], col, refl))
    names = {m.name: i for i, m in enumerate(materials)}
    meshes = _meshes(doc, where)
    all_tris, all_names, sources = [], [], []
    for i, mesh in enumerate(meshes):
        ctx = "mesh" if len(meshes) == 1 and isinstance(doc["mesh"], dict) else f"mesh {i + 1}"
        tris, mat_names, source = _mesh(mesh, path, ctx)
        all_tris.append(tris)
        all_names.append(mat_names)
        sources.append(source)
    tris = np.concatenate(all_tris)
    mat_names = np.concatenate(all_names)
    source = " + ".join(sources)
    # materials named by the meshes but not declared get a default grey
    for nm in dict.fromkeys(mat_names.tolist()):
        if nm not in names:
            names[nm] = len(materials)
            materials.append(Material(nm, np.array([0.8, 0.8, 0.8]), 0.0))
    mat = np.array([names[nm] for nm in mat_names.tolist()], dtype=np.int64)
    cam_t = doc.get("camera", {})
    auto = auto_camera(tris, float(cam_t.get("fov", 40.0)))
    cam = Camera(
        _vec3(where, "camera", "eye", cam_t["eye"]) if "eye" in cam_t else auto.eye,
        _vec3(where, "camera", "look_at", cam_t["look_at"]) if "look_at" in cam_t else auto.look_at,
        _vec3(where, "camera", "up", cam_t["up"]) if "up" in cam_t else auto.up,
        float(cam_t.get("fov", 40.0)))
    if not 0 < cam.fov < 180:
        raise SceneError(f"{where}: [camera] fov must be in (0, 180), got {cam.fov}")
    if np.linalg.norm(cam.look_at - cam.eye) == 0:
        raise SceneError(f"{where}: [camera] eye and look_at coincide")
    img = doc.get("image", {})
    w = width or img.get("width", 64)
    h = height or img.get("height", 64)
    if not (1 <= w <= 16384 and 1 <= h <= 16384):
        raise SceneError(f"{where}: image size {w}x{h} out of range (1..16384)")
    lights = []
    for i, lt in enumerate(doc.get("light", [])):
        if "position" not in lt:
            raise SceneError(f"{where}: [light {i + 1}] needs a position")
        lights.append(Light(_vec3(where, f"light {i + 1}", "position", lt["position"]),
                            float(lt.get("intensity", 1.0))))
    depth = doc.get("render", {}).get("max_depth", 0)
    if not 0 <= depth <= 8:
        raise SceneError(f"{where}: [render] max_depth must be in 0..8, got {depth}")
    bt = doc.get("bvh", {})
    leaf = bt.get("leaf_size", 4)
    if not 1 <= leaf <= 16:
        raise SceneError(f"{where}: [bvh] leaf_size must be in 1..16, got {leaf}")
    try:
        build = Build(int(leaf), None if "pass_cost" not in bt else float(bt["pass_cost"]),
                      float(bt.get("spatial", 0.0)), bool(bt.get("drop_degenerate", False)))
    except ValueError as e:
        raise SceneError(f"{where}: [bvh] {e}") from None
    name = doc.get("scene", {}).get("name", path.stem)
    return SceneSpec(name, source, tris, mat, materials, cam, int(w), int(h), lights,
                     int(depth), build)
