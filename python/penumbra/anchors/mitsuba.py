"""Mitsuba 3 as an independent anchor: render a SceneData from the same arrays.

Nothing is re-read from the scene file: the meshes are ``mi.Mesh`` objects
filled from ``SceneData.meshes`` (positions transformed by their instance
matrices in float64 numpy), and the dicts of the README's "Scene dictionaries"
table are translated one by one.

Conventions matched to Penumbra (each checked by a render, see
``tests/refs/README.md``):

* Front face = side of (p1 - p0) x (p2 - p0), the same rule as Mitsuba's mesh
  (an ``area`` emitter emits only on that side). A mirroring instance
  (det M < 0) has its winding flipped so that the front stays the object-space
  front.
* Camera: ours looks along local -Z, +Y up, +X right. Mitsuba's looks along
  local +Z, +Y up and +X to the image's *left*, so the Mitsuba camera is ours
  rotated 180 degrees about local Y: ``M_mi = M @ diag(-1, 1, -1, 1)``.
  Image row 0 is the top in both.
* Materials: ``twosided`` ``diffuse`` with ``base_color`` as reflectance; ``dielectric``
  (smooth: ``dielectric``; rough: ``roughdielectric`` GGX, alpha = roughness²);
  ``emission`` becomes an ``area`` emitter on the mesh (both sides for
  ``emission_two_sided``: a flipped copy of the triangles a hair behind).
  Only these are translated; other material types, alpha cut-outs and
  environment textures raise ``ValueError`` rather than render differently.
* Lights: point -> ``point``; sphere -> ``sphere`` shape with an ``area``
  emitter (radiance, or intensity/(pi r^2)) and a black BSDF; rect / disk ->
  ``rectangle`` / ``disk`` emitting toward local -Z with a black BSDF.
  These shapes are visible to camera rays and occlude, as Mitsuba's are.
* Film: ``hdrfilm`` with a ``box`` filter; sampler ``independent``;
  integrator ``path`` (max_depth -1 = unbounded, 1 = emitters seen directly,
  2 = direct light), ``hide_emitters`` false.

The scalar variant can hang at interpreter exit: callers that run Mitsuba in
their own process should flush and ``os._exit``, or use
:func:`render_mitsuba_subprocess`.
"""

from __future__ import annotations

import glob
import os
import pickle
import re
import subprocess
import sys
import tempfile
from typing import Optional

import numpy as np

from ..scene_data import SceneData

_FLIP_CAMERA = np.diag([-1.0, 1.0, -1.0, 1.0])


# --------------------------------------------------------------------------
# importing Mitsuba


def _find_libllvm() -> Optional[str]:
    """A libLLVM shared library new enough for drjit (>= 16), newest first."""
    found = []
    pats = [
        "/usr/lib/x86_64-linux-gnu/libLLVM*.so*",
        "/usr/lib/aarch64-linux-gnu/libLLVM*.so*",
        "/usr/lib/llvm-*/lib/libLLVM*.so*",
        "/usr/local/lib/libLLVM*.so*",
    ]
    for pat in pats:
        for p in glob.glob(pat):
            m = re.search(r"libLLVM(?:-|\.so\.)(\d+)", os.path.basename(p))
            if m and int(m.group(1)) >= 16:
                found.append((int(m.group(1)), p))
    if not found:
        return None
    found.sort(reverse=True)
    return found[0][1]


def _import_mitsuba(variant: str):
    if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ:
        lib = _find_libllvm()
        if lib is not None:
            os.environ["DRJIT_LIBLLVM_PATH"] = lib
    import mitsuba as mi  # noqa: PLC0415

    mi.set_variant(variant)
    return mi


def mitsuba_available(variant: str = "scalar_rgb") -> bool:
    """True if ``mitsuba`` imports and ``variant`` can be set and can trace.

    Checked in a subprocess (with a timeout), so a missing libLLVM or a hang
    does not take the caller with it.
    """
    code = (
        "import os, sys\n"
        "try:\n"
        "    import mitsuba as mi\n"
        "    mi.set_variant(%r)\n"
        "    s = mi.load_dict({'type': 'scene', 's': {'type': 'sphere'}})\n"
        "    s.ray_intersect(mi.Ray3f(mi.Point3f(0, 0, -3), mi.Vector3f(0, 0, 1)))\n"
        "    ok = True\n"
        "except Exception:\n"
        "    ok = False\n"
        "sys.stdout.write('OK' if ok else 'NO'); sys.stdout.flush(); os._exit(0)\n"
    ) % variant
    env = dict(os.environ)
    if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in env:
        lib = _find_libllvm()
        if lib is not None:
            env["DRJIT_LIBLLVM_PATH"] = lib
    try:
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env
        )
    except (OSError, subprocess.TimeoutExpired):
        return False
    return out.stdout.strip().endswith("OK")


def mitsuba_versions() -> dict:
    """{"mitsuba": ..., "drjit": ...} of the installed packages (no import)."""
    from importlib import metadata  # noqa: PLC0415

    res = {}
    for name in ("mitsuba", "drjit"):
        try:
            res[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            res[name] = None
    return res


# --------------------------------------------------------------------------
# scene translation (numpy side; no Mitsuba needed)


def _rgb(mi, value):
    v = [float(x) for x in value]
    if len(v) != 3:
        raise ValueError(f"expected an RGB triple, got {value!r}")
    return {"type": "rgb", "value": v}


def _scene_diag(sd: SceneData) -> float:
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for inst in sd.instances:
        p = _transform_points(sd.meshes[inst.mesh].positions, inst.transform)
        if len(p):
            lo = np.minimum(lo, p.min(axis=0))
            hi = np.maximum(hi, p.max(axis=0))
    if not np.all(np.isfinite(lo)):
        return 1.0
    return float(max(np.linalg.norm(hi - lo), 1e-6))


def _transform_points(p, m):
    p = np.asarray(p, dtype=np.float64).reshape(-1, 3)
    m = np.asarray(m, dtype=np.float64).reshape(4, 4)
    q = p @ m[:3, :3].T + m[:3, 3]
    w = p @ m[3, :3] + m[3, 3]
    if not np.allclose(w, 1.0):
        q = q / w[:, None]
    return q


def _instance_triangles(mesh, transform):
    """World-space positions (f64 [V,3]), indices (u32 [T,3]), normals or None
    (f64 [V,3], one per vertex after un-welding per-corner normals)."""
    m = np.asarray(transform, dtype=np.float64).reshape(4, 4)
    pos = np.asarray(mesh.positions, dtype=np.float64).reshape(-1, 3)
    idx = np.asarray(mesh.indices, dtype=np.int64).reshape(-1, 3)
    nrm = None
    if mesh.normals is not None:
        n = np.asarray(mesh.normals, dtype=np.float64)
        if n.ndim == 3 or (n.ndim == 2 and n.shape[0] == 3 * len(idx) and n.shape[0] != len(pos)):
            # per corner: un-weld so that every corner is its own vertex
            n = n.reshape(-1, 3)
            pos = pos[idx.reshape(-1)]
            idx = np.arange(3 * len(idx), dtype=np.int64).reshape(-1, 3)
        nrm = n.reshape(-1, 3)
    wpos = _transform_points(pos, m)
    if nrm is not None:
        nm = np.linalg.inv(m[:3, :3]).T
        nrm = nrm @ nm.T
        ln = np.linalg.norm(nrm, axis=1, keepdims=True)
        nrm = np.where(ln > 0, nrm / np.maximum(ln, 1e-300), np.array([0.0, 0.0, 1.0]))
    if np.linalg.det(m[:3, :3]) < 0:
        idx = idx[:, [0, 2, 1]]
    return wpos, idx.astype(np.uint32), nrm


def _compact(pos, idx, nrm, tri_mask):
    """Sub-mesh of the triangles in tri_mask, with only the vertices they use."""
    sub = idx[tri_mask]
    used, inv = np.unique(sub.reshape(-1), return_inverse=True)
    return (
        pos[used],
        inv.reshape(-1, 3).astype(np.uint32),
        None if nrm is None else nrm[used],
    )


def _face_normals(pos, idx):
    p0, p1, p2 = pos[idx[:, 0]], pos[idx[:, 1]], pos[idx[:, 2]]
    n = np.cross(p1 - p0, p2 - p0)
    ln = np.linalg.norm(n, axis=1, keepdims=True)
    return n / np.maximum(ln, 1e-300)


# --------------------------------------------------------------------------
# building the Mitsuba scene


_MATERIAL_KEYS = {"type", "base_color", "emission", "emission_two_sided", "alpha"}
_DIELECTRIC_KEYS = {"type", "ior", "roughness", "thin_walled", "transmission_color", "alpha"}
#: Below this roughness the engine's dielectric is a delta lobe (README, materials).
_DELTA_ROUGHNESS = 0.018


def _bsdf_dict(mi, name: str, mat: dict) -> dict:
    """The Mitsuba BSDF of a diffuse material (two-sided) or a smooth / rough dielectric
    (GGX, alpha = roughness², as the engine; the normal's side is outside)."""
    if mat.get("type", "diffuse") != "dielectric":
        return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": _rgb(mi, _material_dict(name, mat))}}
    extra = set(mat) - _DIELECTRIC_KEYS
    if extra:
        raise ValueError(f"material {name!r}: keys {sorted(extra)} are not supported by the Mitsuba anchor")
    if mat.get("thin_walled") or float(mat.get("alpha", 1.0)) != 1.0:
        raise ValueError(f"material {name!r}: thin-walled or cut-out glass is not supported by the Mitsuba anchor")
    d = {"int_ior": float(mat.get("ior", 1.5)), "ext_ior": 1.0,
         "specular_transmittance": _rgb(mi, mat.get("transmission_color", [1.0, 1.0, 1.0]))}
    r = float(mat.get("roughness", 0.0))
    if r < _DELTA_ROUGHNESS:
        return {"type": "dielectric", **d}
    return {"type": "roughdielectric", "distribution": "ggx", "alpha": r * r, **d}


def _material_dict(name: str, mat: dict):
    """base_color of a diffuse material; anything the anchor cannot render
    the same way raises, so that no comparison silently differs."""
    t = mat.get("type", "diffuse")
    if t != "diffuse":
        raise ValueError(f"material {name!r}: type {t!r} is not supported by the Mitsuba anchor "
                         "(diffuse and dielectric only)")
    extra = set(mat) - _MATERIAL_KEYS
    if extra:
        raise ValueError(f"material {name!r}: keys {sorted(extra)} are not supported by the Mitsuba anchor")
    if float(mat.get("alpha", 1.0)) != 1.0:
        raise ValueError(f"material {name!r}: alpha cut-outs are not supported by the Mitsuba anchor")
    return mat.get("base_color", [0.8, 0.8, 0.8])


def _make_mesh(mi, name, pos, idx, nrm, bsdf, emitter=None):
    props = mi.Properties()
    props["bsdf"] = bsdf
    if emitter is not None:
        props["emitter"] = emitter
    has_n = nrm is not None
    mesh = mi.Mesh(
        name,
        vertex_count=int(len(pos)),
        face_count=int(len(idx)),
        has_vertex_normals=has_n,
        has_vertex_texcoords=False,
        props=props,
    )
    params = mi.traverse(mesh)
    ftype = type(params["vertex_positions"])
    utype = type(params["faces"])
    params["vertex_positions"] = ftype(np.ascontiguousarray(pos, dtype=np.float32).ravel())
    params["faces"] = utype(np.ascontiguousarray(idx, dtype=np.uint32).ravel())
    if has_n:
        params["vertex_normals"] = ftype(np.ascontiguousarray(nrm, dtype=np.float32).ravel())
    params.update()
    return mesh


def _black_bsdf():
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}}


def _camera_dict(mi, cam: dict, size, spp, seed, diag):
    w, h = int(size[0]), int(size[1])
    ctype = cam.get("type", "pinhole")
    m = np.asarray(cam.get("transform", np.eye(4)), dtype=np.float64).reshape(4, 4)
    r = m[:3, :3].copy()
    scale = np.linalg.norm(r, axis=0)
    if np.any(scale <= 0):
        raise ValueError("camera transform is singular")
    r = r / scale  # Mitsuba forbids scale in a perspective camera's to_world
    rigid = np.eye(4)
    rigid[:3, :3] = r
    rigid[:3, 3] = m[:3, 3]
    fov_axis = cam.get("fov_axis", "x")
    if fov_axis not in ("x", "y"):
        raise ValueError(f"camera fov_axis {fov_axis!r}")
    shift = [float(s) for s in cam.get("shift", [0.0, 0.0])]
    aspect = w / h
    near = 1e-6 * diag
    far = 1e4 * diag
    film = {
        "type": "hdrfilm",
        "width": w,
        "height": h,
        "rfilter": {"type": "box"},
        "pixel_format": "rgb",
        "component_format": "float32",
    }
    sampler = {"type": "independent", "sample_count": int(spp), "seed": int(seed)}
    d = {"film": film, "sampler": sampler, "near_clip": near, "far_clip": far}
    # shift is in units of the fov_axis extent; Mitsuba's principal point
    # offset is in units of the film (x right, y down)
    if fov_axis == "x":
        ppx, ppy = shift[0], -shift[1] * aspect
    else:
        ppx, ppy = shift[0] / aspect, -shift[1]
    if ctype == "perspective":
        ctype = "pinhole"
    if ctype == "thin_lens":
        # defaults as the engine's (src/scene/camera.rs)
        if "aperture_radius" in cam:
            ar = float(cam["aperture_radius"])
        else:
            n = float(cam.get("fstop", 0.0))
            ar = float(cam.get("focal_length", 0.05)) / (2.0 * n) if n > 0 else 0.0
        if ar <= 0.0:
            ctype = "pinhole"
    if ctype in ("pinhole", "thin_lens"):
        fov = float(cam.get("fov", 40.0))
        d.update(
            {
                "fov": fov,
                "fov_axis": fov_axis,
                "to_world": mi.ScalarTransform4f((rigid @ _FLIP_CAMERA).tolist()),
            }
        )
        if ctype == "pinhole":
            d["type"] = "perspective"
            d["principal_point_offset_x"] = ppx
            d["principal_point_offset_y"] = ppy
        else:
            if shift != [0.0, 0.0]:
                raise ValueError("the Mitsuba anchor has no lens shift for thin_lens cameras")
            d["type"] = "thinlens"
            d["aperture_radius"] = ar
            d["focus_distance"] = float(cam.get("focus_distance", 1.0))
    elif ctype == "orthographic":
        size_ax = float(cam.get("ortho_size", 1.0))
        # Mitsuba's orthographic view is x in [-1, 1], y in [-1/aspect, 1/aspect]
        s = size_ax / 2.0 if fov_axis == "x" else size_ax * aspect / 2.0
        shift_m = np.eye(4)
        shift_m[0, 3] = shift[0] * size_ax
        shift_m[1, 3] = shift[1] * size_ax
        # move the sensor plane back so nothing in front of the camera is clipped
        d.update(
            {
                "type": "orthographic",
                "to_world": mi.ScalarTransform4f(
                    (rigid @ shift_m @ _FLIP_CAMERA @ np.diag([s, s, 1.0, 1.0])).tolist()
                ),
            }
        )
    else:
        raise ValueError(f"camera type {ctype!r} is not supported by the Mitsuba anchor")
    return d


def build_mitsuba_scene(mi, sd: SceneData, size, spp, seed, max_depth=-1, rr_depth=5):
    """The ``mi.Scene`` for ``sd`` (the variant must already be set)."""
    if sd.camera is None:
        raise ValueError("the scene has no camera")
    diag = _scene_diag(sd)
    scene = {"type": "scene"}
    scene["integrator"] = {
        "type": "path",
        "max_depth": int(max_depth),
        "rr_depth": int(rr_depth),
        "hide_emitters": False,
    }
    scene["sensor"] = _camera_dict(mi, sd.camera, size, spp, seed, diag)

    mats = sd.materials if sd.materials else [("default", {"type": "diffuse"})]
    bsdfs = []
    emitters = []
    for name, mat in mats:
        bsdfs.append(mi.load_dict(_bsdf_dict(mi, name, mat)))
        em = [float(x) for x in mat.get("emission", [0.0, 0.0, 0.0])]
        emitters.append((em, bool(mat.get("emission_two_sided", False))) if any(em) else None)

    k = 0
    for inst in sd.instances:
        mesh = sd.meshes[inst.mesh]
        pos, idx, nrm = _instance_triangles(mesh, inst.transform)
        if len(idx) == 0:
            continue
        if mesh.material_ids is None:
            mids = np.zeros(len(mesh.indices), dtype=np.int64)
        else:
            mids = np.asarray(mesh.material_ids, dtype=np.int64).reshape(-1)
        for mid in np.unique(mids):
            if mid < 0 or mid >= len(mats):
                raise ValueError(f"mesh {mesh.name!r}: material id {mid} out of range")
            p, i, n = _compact(pos, idx, nrm, mids == mid)
            em = emitters[mid]
            emitter = None
            if em is not None:
                emitter = mi.load_dict({"type": "area", "radiance": _rgb(mi, em[0])})
            scene[f"mesh{k}"] = _make_mesh(mi, f"{inst.name}.{mid}", p, i, n, bsdfs[mid], emitter)
            k += 1
            if em is not None and em[1]:
                # two-sided emission: a flipped copy a hair behind the front copy,
                # and the front copy a hair in front (so each side sees its own)
                fn = _face_normals(p, i)
                eps = 1e-5 * diag
                vn = np.zeros_like(p)
                np.add.at(vn, i.reshape(-1), np.repeat(fn, 3, axis=0))
                vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-300)
                back = mi.load_dict({"type": "area", "radiance": _rgb(mi, em[0])})
                # keep the original where it is; put the copy behind it
                scene[f"mesh{k}"] = _make_mesh(
                    mi, f"{inst.name}.{mid}.back", p - eps * vn, i[:, [0, 2, 1]],
                    None if n is None else -n, bsdfs[mid], back,
                )
                k += 1

    for j, (name, light) in enumerate(sd.lights):
        lt = light.get("type")
        if lt == "point":
            scene[f"light{j}"] = {
                "type": "point",
                "position": [float(x) for x in light["position"]],
                "intensity": _rgb(mi, light["intensity"]),
            }
        elif lt == "sphere":
            rad = float(light["radius"])
            if "radiance" in light:
                L = [float(x) for x in light["radiance"]]
            else:
                L = [float(x) / (np.pi * rad * rad) for x in light["intensity"]]
            scene[f"light{j}"] = {
                "type": "sphere",
                "center": [float(x) for x in light["position"]],
                "radius": rad,
                "bsdf": _black_bsdf(),
                "emitter": {"type": "area", "radiance": _rgb(mi, L)},
            }
        elif lt in ("rect", "disk"):
            t = np.asarray(light.get("transform", np.eye(4)), dtype=np.float64).reshape(4, 4)
            if lt == "rect":
                local = np.diag([float(light["width"]) / 2, float(light["height"]) / 2, 1.0, 1.0])
                stype = "rectangle"
            else:
                rr = float(light["radius"])
                local = np.diag([rr, rr, 1.0, 1.0])
                stype = "disk"
            # Mitsuba's shape faces local +Z; ours emits toward local -Z:
            # rotate 180 degrees about local X
            to_world = t @ local @ np.diag([1.0, -1.0, -1.0, 1.0])
            L = _rgb(mi, light["radiance"])
            scene[f"light{j}"] = {
                "type": stype,
                "to_world": mi.ScalarTransform4f(to_world.tolist()),
                "bsdf": _black_bsdf(),
                "emitter": {"type": "area", "radiance": L},
            }
            if light.get("two_sided", False):
                # the back copy sits a hair behind (toward local +Z) and faces +Z
                off = np.eye(4)
                off[2, 3] = 1e-5 * diag / max(np.linalg.norm(t[:3, 2]), 1e-300)
                scene[f"light{j}_back"] = {
                    "type": stype,
                    "to_world": mi.ScalarTransform4f((t @ off @ local).tolist()),
                    "bsdf": _black_bsdf(),
                    "emitter": {"type": "area", "radiance": L},
                }
        else:
            raise ValueError(f"light {name!r}: type {lt!r} is not supported by the Mitsuba anchor")

    env = sd.environment
    if env is not None and (set(env) - {"color"}) and env.get("texture") is not None:
        raise ValueError("environment textures are not supported by the Mitsuba anchor (constant colour only)")
    if env is not None and any(float(x) != 0.0 for x in env.get("color", [0, 0, 0])):
        scene["environment"] = {"type": "constant", "radiance": _rgb(mi, env["color"])}

    return mi.load_dict(scene)


def render_mitsuba(
    scene_data: SceneData,
    size=(64, 64),
    spp: int = 64,
    seed: int = 0,
    variant: str = "scalar_rgb",
    max_depth: int = -1,
    rr_depth: int = 5,
    timings: Optional[dict] = None,
) -> np.ndarray:
    """Render ``scene_data`` with Mitsuba 3's ``path`` integrator.

    Returns float32 [H, W, 3], row 0 at the top. If ``timings`` is a dict it
    receives ``build`` (scene translation + load) and ``render`` seconds.
    """
    import time  # noqa: PLC0415

    t0 = time.perf_counter()
    mi = _import_mitsuba(variant)
    scene = build_mitsuba_scene(mi, scene_data, size, spp, seed, max_depth, rr_depth)
    t1 = time.perf_counter()
    img = mi.render(scene, seed=int(seed), spp=int(spp))
    out = np.array(img, dtype=np.float32)
    t2 = time.perf_counter()
    if timings is not None:
        timings["build"] = t1 - t0
        timings["render"] = t2 - t1
    if out.ndim == 3 and out.shape[2] > 3:
        out = out[:, :, :3]
    return np.ascontiguousarray(out)


# --------------------------------------------------------------------------
# out-of-process rendering (the scalar variant can hang at exit)


def render_mitsuba_subprocess(scene_data: SceneData, timeout: float = 3600.0, **kwargs):
    """:func:`render_mitsuba` in a fresh interpreter; returns (image, timings)."""
    with tempfile.TemporaryDirectory(prefix="penumbra-mi-") as tmp:
        inp = os.path.join(tmp, "in.pkl")
        outp = os.path.join(tmp, "out.npz")
        with open(inp, "wb") as f:
            pickle.dump({"scene": scene_data, "kwargs": kwargs}, f)
        pkg_root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
        env = dict(os.environ)
        env["PYTHONPATH"] = pkg_root + os.pathsep + env.get("PYTHONPATH", "")
        proc = subprocess.run(
            [sys.executable, "-m", "penumbra.anchors.mitsuba", inp, outp],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
        )
        if proc.returncode != 0 or not os.path.exists(outp):
            raise RuntimeError(
                f"Mitsuba subprocess failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}"
            )
        z = np.load(outp)
        return z["image"], {"build": float(z["build"]), "render": float(z["render"])}


def _main(argv):
    inp, outp = argv[1], argv[2]
    with open(inp, "rb") as f:
        job = pickle.load(f)
    timings = {}
    img = render_mitsuba(job["scene"], timings=timings, **job["kwargs"])
    np.savez(outp, image=img, build=timings["build"], render=timings["render"])
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


if __name__ == "__main__":
    _main(sys.argv)
