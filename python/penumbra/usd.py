"""Read a USD stage (pxr, from usd-core) into a :class:`SceneData`.

``read_usd(path)`` returns flat numpy arrays and engine dicts; ``load_usd(path)``
builds a ``penumbra.Scene`` from them and returns ``(scene, warnings)``.

Conventions. The engine's world is Z-up, metres, column vectors (``p' = M @ p``).
USD matrices are row-vector (translation in the last row), so they are
transposed, and the stage's ``upAxis`` / ``metersPerUnit`` become one world
matrix premultiplied onto every transform (instances, lights, camera). Meshes
stay in their local space; each mesh prim gives one ``MeshData`` plus one
``InstanceData`` carrying its world matrix.

Supported: ``Mesh`` (any polygon sizes, fan-triangulated; holes; normals and
``st`` with vertex/varying/faceVarying/uniform/constant interpolation;
``leftHanded`` orientation; ``doubleSided`` makes emission two-sided; an authored
``subdivisionScheme`` refined by :mod:`penumbra.usd_subdiv`),
materials bound directly or through GeomSubsets —
MaterialX OpenPBR / Standard Surface in preference to UsdPreviewSurface, with
base colour textures (UsdUVTexture / MaterialX image → ``add_texture`` +
``base_color_texture``), see :mod:`penumbra.materials_usd` —, the UsdLux lights
``RectLight``, ``DiskLight``, ``SphereLight`` (a point light when radius 0 or
``treatAsPoint``; a spot with ``ShapingAPI``), ``DistantLight`` and ``DomeLight`` /
``DomeLight_1`` (the environment), see :mod:`penumbra.usd_lights` (units,
colour temperature, dome orientation, Blender exporter quirks), the first
``Camera`` (or the ``UsdRender.Settings`` camera; without one, a framing camera from
:mod:`penumbra.usd_framing`) and the settings' resolution. ``.mtlx`` files referenced
from the stage are read by :mod:`penumbra.mtlx`. Light units: L = intensity · 2^exposure · color, divided by the
world-space area when ``normalize``; so a normalized SphereLight of intensity
P/π emits P watts whatever its radius (what Blender writes for a P W point
light). Textures are decoded by :mod:`penumbra.textures` and stored in
``SceneData.textures`` (ids = list index). Instancing stays instancing:
an instanceable prim's prototype and each PointInstancer prototype are read
once and shared (one ``MeshData``, one ``InstanceData`` per placement; the
point instancer's ``invisibleIds`` / ``inactiveIds`` mask is honoured).
Time-sampled values are read at ``frame`` (default: ``startTimeCode``).
Anything else that would render
(other gprims, other lights, …) yields one warning naming the prim,
never silence. Bad input raises ``FileNotFoundError`` / ``ValueError`` naming the
file or prim; a missing or corrupt texture file is a warning naming it.
"""

from __future__ import annotations

import math
import os
import re
from typing import Optional

import numpy as np

from . import textures as _textures
from .materials_usd import TextureRef, read_material
from .mtlx import attach_mtlx_references
from .scene_data import InstanceData, MeshData, SceneData
from .usd_framing import describe as describe_framing
from .usd_framing import framing_camera
from .usd_lights import LIGHT_TYPES, LightConverter
from .usd_subdiv import DEFAULT_LEVEL as DEFAULT_SUBDIVISION_LEVEL
from .usd_subdiv import MAX_LEVEL as MAX_SUBDIVISION_LEVEL
from .usd_subdiv import subdivide, vertex_normals
from .usd_visibility import ray_visibility

DEFAULT_MATERIAL = ("default", {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]})
# UsdLux light types the engine has; others (Cylinder, Geometry, Portal, ...) warn.
_SUPPORTED_LIGHTS = LIGHT_TYPES


def load_usd(path, frame: Optional[float] = None, subdivision_level: int = DEFAULT_SUBDIVISION_LEVEL):
    """Load a USD file into a ``penumbra.Scene``: returns ``(scene, warnings)``."""
    d = read_usd(path, frame, subdivision_level=subdivision_level)
    return d.build(), d.warnings


def read_usd(path, frame: Optional[float] = None,
             subdivision_level: int = DEFAULT_SUBDIVISION_LEVEL) -> SceneData:
    """Read the USD file at ``path`` into a :class:`SceneData` (see module doc).

    ``frame``: the time code whose time samples are read (default: the stage's
    ``startTimeCode`` when it has a time code range, else the default values).
    ``subdivision_level``: refinement steps of meshes whose ``subdivisionScheme`` is
    ``catmullClark`` / ``bilinear`` (0: their cage), see :mod:`penumbra.usd_subdiv`."""
    from pxr import Usd

    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"USD file not found: {path}")
    try:
        stage = Usd.Stage.Open(path, Usd.Stage.LoadAll)
    except Exception as e:  # pxr raises Tf.ErrorException on parse errors
        raise ValueError(f"cannot open USD file {path}: {_first_line(e)}") from None
    if stage is None:
        raise ValueError(f"cannot open USD file {path}: not a USD stage")
    if frame is not None and not math.isfinite(float(frame)):
        raise ValueError(f"{path}: frame must be a finite number, got {frame!r}")
    mtlx_warnings: list = []
    mtlx_layers = attach_mtlx_references(stage, mtlx_warnings.append)  # noqa: F841 (kept alive while read)
    try:
        level = int(subdivision_level)
    except (TypeError, ValueError):
        raise ValueError(f"subdivision_level must be an integer, got {subdivision_level!r}") from None
    if not 0 <= level <= MAX_SUBDIVISION_LEVEL:
        raise ValueError(f"subdivision_level must be in 0..{MAX_SUBDIVISION_LEVEL}, got {level}")
    data = _Reader(stage, frame, level).read()
    data.warnings[:0] = mtlx_warnings
    return data


def _first_line(e: Exception) -> str:
    """The message of a pxr error without its C++ location ("Error in '...' at line N in file F : 'msg'")."""
    lines = [ln.strip() for ln in str(e).splitlines() if ln.strip()]
    if not lines:
        return type(e).__name__
    m = re.match(r"Error in '.*?' at line \d+ in file .*? : '(.*)'$", lines[0])
    return m.group(1) if m else lines[0]


def _world_matrix(stage, warnings) -> np.ndarray:
    """The stage→engine matrix: metersPerUnit scale and Y-up → Z-up rotation."""
    from pxr import UsdGeom

    if not stage.HasAuthoredMetadata("metersPerUnit"):
        warnings.append("stage has no metersPerUnit; using the USD default 0.01 (centimetres)")
    mpu = float(UsdGeom.GetStageMetersPerUnit(stage))
    w = np.eye(4) * mpu
    w[3, 3] = 1.0
    if UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y:
        # +90° about X: +Y -> +Z, +Z -> -Y.
        rot = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], float)
        w = rot @ w
    return w


class _Reader:
    """One pass over a stage; collects into ``self.data``."""

    def __init__(self, stage, frame: Optional[float] = None, subdivision_level: int = 0):
        from pxr import Usd, UsdGeom

        self.stage = stage
        self.subdivision_level = subdivision_level
        self.data = SceneData()
        self.warn = self.data.warnings.append
        self.mpu = float(UsdGeom.GetStageMetersPerUnit(stage))
        self.world = _world_matrix(stage, self.data.warnings)
        if frame is not None:
            self.time = Usd.TimeCode(float(frame))
        elif stage.HasAuthoredTimeCodeRange():
            self.time = Usd.TimeCode(stage.GetStartTimeCode())
        else:
            self.time = Usd.TimeCode.Default()
        self.xforms = UsdGeom.XformCache(self.time)
        self.material_index: dict[str, int] = {}
        self.material_uv: dict[int, tuple[str, str]] = {}  # material -> (primvar, texture node) of its texture
        self.default_material: Optional[int] = None
        self.texture_index: dict = {}
        self.cameras = []
        self.lights = LightConverter(self)
        # instancing: prototype key -> [(mesh index, prototype-root -> mesh matrix, relative path)]
        self.prototypes: dict = {}

    def read(self) -> SceneData:
        from pxr import Usd

        it = iter(Usd.PrimRange(self.stage.GetPseudoRoot()))
        for prim in it:
            if prim.IsPseudoRoot():
                continue
            if self.hidden(prim):
                it.PruneChildren()
                continue
            path = str(prim.GetPath())
            try:
                if prim.IsInstance():
                    self.instanceable(prim)
                    it.PruneChildren()
                elif self.is_point_instancer(prim):
                    self.point_instancer(prim)
                    it.PruneChildren()
                elif self.is_mesh(prim):
                    k = self.mesh(prim)
                    if k is not None:
                        self.data.instances.append(InstanceData(k, self.world_of(prim), path,
                                                                ray_visibility(prim, self.time)))
                elif self.is_camera(prim):
                    self.cameras.append(prim)
                elif self.is_light(prim):
                    if prim.GetTypeName() in _SUPPORTED_LIGHTS:
                        self.lights.convert(prim)
                    else:
                        self.warn(f"{path}: {prim.GetTypeName() or 'light'} lights are not supported yet; skipped")
                elif self.is_gprim(prim):
                    self.warn(f"{path}: {prim.GetTypeName()} prims are not supported yet (only Mesh); skipped")
            except (ValueError, TypeError, OverflowError) as e:
                # a bad value names its prim (unless the message does already)
                if path in str(e):
                    raise
                raise type(e)(f"{path}: {e}") from e
        self.camera_and_resolution()
        self.drop_unused_materials()
        self.lights = None  # break the reader <-> converter cycle: the stage (and its layer) must go now
        return self.data

    # -- prim kinds -----------------------------------------------------------

    def hidden(self, prim) -> bool:
        """Guides, proxies and invisible prims are not rendered (their subtree neither)."""
        from pxr import UsdGeom

        if not prim.IsA(UsdGeom.Imageable):
            return False
        img = UsdGeom.Imageable(prim)
        if img.ComputePurpose() in (UsdGeom.Tokens.guide, UsdGeom.Tokens.proxy):
            return True
        return img.ComputeVisibility(self.time) == UsdGeom.Tokens.invisible

    @staticmethod
    def is_point_instancer(prim) -> bool:
        from pxr import UsdGeom

        return prim.IsA(UsdGeom.PointInstancer)

    @staticmethod
    def is_mesh(prim) -> bool:
        from pxr import UsdGeom

        return prim.IsA(UsdGeom.Mesh)

    @staticmethod
    def is_camera(prim) -> bool:
        from pxr import UsdGeom

        return prim.IsA(UsdGeom.Camera)

    @staticmethod
    def is_light(prim) -> bool:
        from pxr import UsdLux

        return bool(prim.HasAPI(UsdLux.LightAPI) or prim.IsA(UsdLux.BoundableLightBase)
                    or prim.IsA(UsdLux.NonboundableLightBase))

    @staticmethod
    def is_gprim(prim) -> bool:
        from pxr import UsdGeom

        return prim.IsA(UsdGeom.Gprim)

    # -- instancing -------------------------------------------------------------

    def instanceable(self, prim):
        """An instanceable prim: its prototype's meshes are read once (per bound material of the
        instance, which its content inherits) and shared by every instance, each with its own
        transform — the engine's two-level BVH keeps one copy of the triangles."""
        from pxr import UsdShade

        proto = prim.GetPrototype()
        mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial(UsdShade.Tokens.full)
        key = ("instance", str(proto.GetPath()), str(mat.GetPath()) if mat else "")
        if key not in self.prototypes:
            self.prototypes[key] = self.subtree(prim, include_root=False)
        self.place(self.prototypes[key], self.world_of(prim), str(prim.GetPath()))

    def point_instancer(self, prim):
        """A PointInstancer: every prototype subtree is read once; each visible, active instance
        places it with the instancer's world matrix times the instance transform (which includes
        the prototype root's own transform, as UsdGeom specifies)."""
        from pxr import UsdGeom

        path = str(prim.GetPath())
        pi = UsdGeom.PointInstancer(prim)
        targets = pi.GetPrototypesRel().GetTargets()
        protos = [self.stage.GetPrimAtPath(t) for t in targets]
        indices = _arr(pi.GetProtoIndicesAttr().Get(self.time), np.int64)
        if len(indices) == 0:
            self.warn(f"{path}: PointInstancer has no protoIndices; nothing instanced")
            return
        if not protos:
            self.warn(f"{path}: PointInstancer has no prototypes; skipped")
            return
        bad = (indices < 0) | (indices >= len(protos))
        if bad.any():
            raise ValueError(
                f"{path}: protoIndices out of range [0, {len(protos)}) "
                f"({int(bad.sum())} of {len(indices)} instances)"
            )
        xf = pi.ComputeInstanceTransformsAtTime(
            self.time, self.time, UsdGeom.PointInstancer.IncludeProtoXform, UsdGeom.PointInstancer.IgnoreMask
        )
        if xf is None or len(xf) != len(indices):
            raise ValueError(f"{path}: cannot compute the instance transforms (positions, orientations and "
                             f"scales must have one entry per protoIndices entry)")
        xf = np.transpose(np.array(xf, dtype=np.float64).reshape(-1, 4, 4), (0, 2, 1))
        if not np.isfinite(xf).all():
            raise ValueError(f"{path}: instance transforms contain NaN or Inf")
        mask = pi.ComputeMaskAtTime(self.time)
        keep = np.asarray(mask, dtype=bool) if mask is not None and len(mask) else np.ones(len(indices), bool)
        parts = []
        for k, proto in enumerate(protos):
            if not proto or not proto.IsValid():
                self.warn(f"{path}: prototype {targets[k]} does not exist; its instances are skipped")
                parts.append([])
                continue
            key = ("point", str(proto.GetPath()))
            if key not in self.prototypes:
                self.prototypes[key] = self.subtree(proto, include_root=True)
            parts.append(self.prototypes[key])
        # parts are in the prototype root's local frame; xf[i] already holds the root's own
        # transform as its most local component
        world = self.world_of(prim)
        for i in np.flatnonzero(keep):
            k = int(indices[i])
            if parts[k]:
                self.place(parts[k], world @ xf[i], f"{path}[{i}]")

    def subtree(self, root, include_root: bool):
        """The meshes below ``root`` (instance proxies included), each with its matrix relative to
        ``root``'s world frame: ``[(mesh index, matrix, relative path)]``."""
        from pxr import Usd

        inv_root = np.linalg.inv(self.world_of(root))
        root_path = str(root.GetPath())
        out = []
        it = iter(Usd.PrimRange(root, Usd.TraverseInstanceProxies()))
        for prim in it:
            if prim == root and not include_root:
                continue
            if prim != root and self.hidden(prim):
                it.PruneChildren()
                continue
            rel = str(prim.GetPath())[len(root_path):]
            if self.is_point_instancer(prim):
                self.warn(f"{prim.GetPath()}: a PointInstancer inside a prototype is not supported; skipped")
                it.PruneChildren()
            elif self.is_mesh(prim):
                k = self.mesh(prim)
                if k is not None:
                    out.append((k, inv_root @ self.world_of(prim), rel))
            elif self.is_light(prim) or self.is_camera(prim):
                self.warn(f"{prim.GetPath()}: lights and cameras inside instance prototypes are not "
                          f"supported; skipped")
            elif self.is_gprim(prim):
                self.warn(f"{prim.GetPath()}: {prim.GetTypeName()} prims are not supported yet (only Mesh); skipped")
        return out

    def place(self, parts, matrix: np.ndarray, name: str):
        for k, rel, rel_path in parts:
            self.data.instances.append(InstanceData(k, matrix @ rel, name + rel_path))

    def drop_unused_materials(self):
        """Keep only materials some face uses (a one-sided original replaced by its two-sided copy goes)."""
        used = sorted({int(k) for m in self.data.meshes for k in np.unique(m.material_ids)})
        if len(used) == len(self.data.materials):
            return
        remap = np.zeros(len(self.data.materials), dtype=np.uint32)
        remap[used] = np.arange(len(used), dtype=np.uint32)
        self.data.materials = [self.data.materials[k] for k in used]
        for m in self.data.meshes:
            m.material_ids = remap[m.material_ids]

    # -- geometry -----------------------------------------------------------

    def world_of(self, prim) -> np.ndarray:
        """Local→engine-world matrix of ``prim`` (column vectors, f64)."""
        m = np.array(self.xforms.GetLocalToWorldTransform(prim), dtype=np.float64).T
        return self.world @ m

    def mesh(self, prim):
        from pxr import UsdGeom, UsdLux

        path = str(prim.GetPath())
        if prim.HasAPI(UsdLux.MeshLightAPI):
            self.warn(f"{path}: MeshLightAPI is not supported yet (use an emissive material); light ignored")
        mesh = UsdGeom.Mesh(prim)
        t = self.time
        points = _arr(mesh.GetPointsAttr().Get(t), np.float64).reshape(-1, 3)
        counts = _arr(mesh.GetFaceVertexCountsAttr().Get(t), np.int64)
        fvi = _arr(mesh.GetFaceVertexIndicesAttr().Get(t), np.int64)
        if len(points) == 0 or len(counts) == 0:
            self.warn(f"{path}: empty mesh (no points or no faces); skipped")
            return
        if not np.isfinite(points).all():
            raise ValueError(f"{path}: points contain NaN or Inf")
        if counts.min() < 3:
            raise ValueError(f"{path}: faceVertexCounts has a face with {counts.min()} vertices (need >= 3)")
        if counts.sum() != len(fvi):
            raise ValueError(
                f"{path}: faceVertexCounts sum to {counts.sum()} but there are {len(fvi)} faceVertexIndices"
            )
        if fvi.min() < 0 or fvi.max() >= len(points):
            raise ValueError(
                f"{path}: faceVertexIndices out of range [0, {len(points)}) (min {fvi.min()}, max {fvi.max()})"
            )
        left = mesh.GetOrientationAttr().Get(t) == UsdGeom.Tokens.leftHanded
        holes = _arr(mesh.GetHoleIndicesAttr().Get(t), np.int64)
        n_faces = len(counts)
        refined = subdivide(mesh, t, points, counts, fvi, self.subdivision_level, self.warn, path)
        if refined is not None:
            holes = np.flatnonzero(np.isin(refined.parent, holes)) if len(holes) else holes
            points, counts, fvi = refined.points, refined.counts, refined.fvi
        tri_face, corners = triangulate(counts, flip=left, holes=holes)
        if len(tri_face) == 0:
            self.warn(f"{path}: every face is a hole; skipped")
            return
        topo = (len(points), len(counts), fvi, tri_face, corners, refined)
        if refined is None:
            normals = self.primvar_normals(mesh, path, topo)
        else:  # a subdivision surface's normals come from the surface (USD ignores authored ones)
            normals = (vertex_normals(points, counts, fvi) * (-1.0 if left else 1.0)).astype(np.float32)
        parent = refined.parent[tri_face] if refined is not None else tri_face
        material_ids = self.face_materials(prim, n_faces)[parent].astype(np.uint32)
        uvs = self.primvar_st(mesh, path, topo, self.uv_name(path, mesh, np.unique(material_ids)))
        colors = self.primvar_colors(mesh, path, topo, np.unique(material_ids))
        self.data.meshes.append(
            MeshData(
                name=path,
                positions=points.astype(np.float32),
                indices=fvi[corners].astype(np.uint32),
                normals=normals,
                uvs=uvs,
                material_ids=material_ids,
                colors=colors,
            )
        )
        return len(self.data.meshes) - 1

    def primvar_colors(self, mesh, path, topo, material_ids):
        """The colour attribute the mesh's node programs read (a ``color_attribute`` node's
        primvar, e.g. displayColor from a UsdPrimvarReader_float3), or None."""
        from pxr import UsdGeom

        names = set()
        for k in material_ids:
            k = int(k)
            if 0 <= k < len(self.data.materials):
                for n in self.data.materials[k][1].get("nodes", []):
                    if n.get("type") == "color_attribute":
                        names.add(n.get("attribute_name") or "displayColor")
        if not names:
            return None
        name = sorted(names)[0]
        if len(names) > 1:
            self.warn(f"{path}: its materials read different colour primvars {sorted(names)}; using {name}")
        pv = UsdGeom.PrimvarsAPI(mesh).GetPrimvar(name)
        if not (pv and pv.HasAuthoredValue()):
            self.warn(f"{path}: its material reads primvar {name!r}, which the mesh does not have (black)")
            return None
        return self.expand(pv.ComputeFlattened(self.time), pv.GetInterpolation(), 3,
                           f"{path}: primvars:{name}", topo)

    def primvar_normals(self, mesh, path, topo):
        from pxr import UsdGeom

        pv = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("normals")
        if pv and pv.HasAuthoredValue():
            data, interp = pv.ComputeFlattened(self.time), pv.GetInterpolation()
        else:
            data, interp = mesh.GetNormalsAttr().Get(self.time), mesh.GetNormalsInterpolation()
        return self.expand(data, interp, 3, f"{path}: normals", topo)

    def uv_name(self, path, mesh, material_ids) -> str:
        """The primvar giving this mesh's texture coordinates: ``st`` unless its textures read another
        (one UV set per mesh: conflicting or missing sets warn)."""
        from pxr import UsdGeom

        wanted = {self.material_uv[int(k)] for k in material_ids if int(k) in self.material_uv}
        if not wanted:
            return "st"
        names = sorted({name for name, _ in wanted})
        pvs = UsdGeom.PrimvarsAPI(mesh)
        has = {n: bool(pvs.GetPrimvar(n) and pvs.GetPrimvar(n).HasAuthoredValue()) for n in set(names) | {"st"}}
        pick = next((n for n in names if has[n]), None)
        if len(names) > 1:
            self.warn(f"{path}: its textures read different UV sets {names}; using {pick or 'st'} for all")
        if pick is None:
            nodes = ", ".join(sorted(node for _, node in wanted))
            if has["st"]:
                self.warn(f"{path}: texture ({nodes}) reads primvar {names[0]!r}, which the mesh does not have; "
                          "using its st")
                return "st"
            self.warn(f"{path}: textured ({nodes}) but has no {names[0]!r} texture coordinates; "
                      "the texture is sampled at UV (0, 0)")
            return "st"
        return pick

    def primvar_st(self, mesh, path, topo, name="st"):
        from pxr import UsdGeom

        pv = UsdGeom.PrimvarsAPI(mesh).GetPrimvar(name)
        if not (pv and pv.HasAuthoredValue()):
            return None
        return self.expand(pv.ComputeFlattened(self.time), pv.GetInterpolation(), 2,
                           f"{path}: primvars:{name}", topo)

    def expand(self, data, interp, width, what, topo):
        """A primvar as [V, width] (vertex/varying/constant) or [T, 3, width] (per corner)."""
        if data is None or len(data) == 0:
            return None
        n_points, n_faces, fvi, tri_face, corners, refined = topo
        a = _arr(data, np.float32).reshape(len(data), -1)
        if a.shape[1] != width:
            self.warn(f"{what} have {a.shape[1]} components, expected {width}; ignored")
            return None
        if refined is not None:  # values of the original mesh, carried through the refinement
            r = refined.primvar(a, interp, what, self.warn)
            if r is None:
                return None
            a, interp = r[0].astype(np.float32), r[1]
        expected = {"vertex": n_points, "varying": n_points, "faceVarying": len(fvi), "uniform": n_faces}
        if interp == "constant":
            out = np.broadcast_to(a[:1], (n_points, width)).copy()
        elif interp not in expected:
            self.warn(f"{what}: interpolation {interp!r} not supported; ignored")
            return None
        elif len(a) != expected[interp]:
            self.warn(f"{what}: {interp} needs {expected[interp]} values, found {len(a)}; ignored")
            return None
        elif interp == "faceVarying":
            out = a[corners]
        elif interp == "uniform":
            out = np.repeat(a[tri_face][:, None, :], 3, axis=1)
        else:
            out = a
        if not np.isfinite(out).all():
            self.warn(f"{what} contain NaN or Inf; ignored")
            return None
        return np.ascontiguousarray(out, dtype=np.float32)

    # -- materials ----------------------------------------------------------

    def face_materials(self, prim, n_faces) -> np.ndarray:
        """Material index per face: the prim's binding, overridden by face GeomSubsets."""
        from pxr import UsdGeom, UsdShade

        api = UsdShade.MaterialBindingAPI(prim)
        ids = np.full(n_faces, self.material_of(prim), dtype=np.int64)
        for subset in api.GetMaterialBindSubsets():
            sp = subset.GetPrim()
            if subset.GetElementTypeAttr().Get() != "face":
                self.warn(f"{sp.GetPath()}: GeomSubset elementType is not 'face'; ignored")
                continue
            idx = _arr(subset.GetIndicesAttr().Get(self.time), np.int64)
            if len(idx) and (idx.min() < 0 or idx.max() >= n_faces):
                self.warn(f"{sp.GetPath()}: GeomSubset face indices out of range; ignored")
                continue
            mat, _ = UsdShade.MaterialBindingAPI(sp).ComputeBoundMaterial(UsdShade.Tokens.full)
            if mat:
                ids[idx] = self.material_index_for(mat)
        if UsdGeom.Mesh(prim).GetDoubleSidedAttr().Get(self.time):
            for k in np.unique(ids):
                ids[ids == k] = self.two_sided(int(k))
        return ids

    def two_sided(self, k: int) -> int:
        """On a ``doubleSided`` mesh an emissive material emits from both faces (as Blender, which
        writes doubleSided = 1, renders it in Cycles): a two-sided copy of material ``k``."""
        name, d = self.data.materials[k]
        if ("emission" not in d and "emission" not in d.get("inputs", {})) or d.get("emission_two_sided"):
            return k
        key = name + ":two_sided"
        if key not in self.material_index:
            self.data.materials.append((key, {**d, "emission_two_sided": True}))
            self.material_index[key] = len(self.data.materials) - 1
            if k in self.material_uv:
                self.material_uv[self.material_index[key]] = self.material_uv[k]
        return self.material_index[key]

    def material_of(self, prim) -> int:
        from pxr import UsdShade

        mat, _ = UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial(UsdShade.Tokens.full)
        return self.material_index_for(mat) if mat else self.default()

    def default(self) -> int:
        if self.default_material is None:
            self.data.materials.append((DEFAULT_MATERIAL[0], dict(DEFAULT_MATERIAL[1])))
            self.default_material = len(self.data.materials) - 1
        return self.default_material

    def material_index_for(self, mat) -> int:
        key = str(mat.GetPath())
        if key not in self.material_index:
            refs: list[TextureRef] = []

            def texture(ref: TextureRef, material: str) -> Optional[int]:
                tid = self.material_texture(ref, material)
                if tid is not None:
                    refs.append(ref)
                return tid

            d = read_material(mat, self.time, self.warn, texture=texture)
            if d is None:
                self.material_index[key] = self.default()
            else:
                self.data.materials.append((key, d))
                self.material_index[key] = len(self.data.materials) - 1
                if refs:
                    self.material_uv[self.material_index[key]] = (refs[0].varname, refs[0].node)
        return self.material_index[key]

    # -- textures -----------------------------------------------------------

    def add_texture(self, name: str, pixels: np.ndarray, wrap: str, key=None) -> int:
        """Register a texture in ``SceneData.textures``; the same ``key`` gives the same id."""
        if key is not None and key in self.texture_index:
            return self.texture_index[key]
        self.data.textures.append((name, pixels, wrap))
        tid = len(self.data.textures) - 1
        if key is not None:
            self.texture_index[key] = tid
        return tid

    def material_texture(self, ref: TextureRef, material: str) -> Optional[int]:
        """Load a base colour texture (channels, scale/bias, clamped to [0, 1]); warn and return None
        if its file is missing or unreadable."""
        keep = f"the material keeps its constant {ref.input}"
        if ref.file is None:
            self.warn(f"{material}: texture {ref.node} has no file; {keep}")
            return None
        key = (os.path.abspath(ref.file), ref.colorspace, ref.wrap, ref.channels, ref.scale, ref.bias)
        if key in self.texture_index:
            return self.texture_index[key]
        try:
            px = _textures.load_texture(ref.file, ref.colorspace, warn=lambda s: self.warn(f"{material}: {s}"))
        except FileNotFoundError:
            self.warn(f"{material}: texture file {ref.shown} not found ({ref.node}); {keep}")
            return None
        except (OSError, ValueError) as e:
            self.warn(f"{material}: {e} ({ref.node}); {keep}")
            return None
        c = px.shape[2]
        if ref.channels in ("r", "g", "b", "a"):
            i = {"r": 0, "g": 1, "b": 2, "a": 3}[ref.channels]
            if c == 1:
                i = 0
            elif c == 2:
                i = 1 if ref.channels == "a" else 0
            elif i >= c:
                self.warn(f"{material}: {ref.shown} has no {ref.channels} channel ({c} channels); using 1")
                px = np.ones(px.shape[:2] + (1,), np.float32)
                i = 0
            px = px[:, :, i:i + 1]
        else:
            px = px[:, :, :3] if c >= 3 else px[:, :, :1]
        px = np.asarray(px, dtype=np.float32)
        scale, bias = np.asarray(ref.scale, np.float32), np.asarray(ref.bias, np.float32)
        if px.shape[2] == 1 and (np.ptp(scale) > 0 or np.ptp(bias) > 0):
            px = np.repeat(px, 3, axis=2)
        if px.shape[2] == 1:
            scale, bias = scale[:1], bias[:1]
        if (scale != 1).any() or (bias != 0).any():
            px = px * scale + bias
        radiance = ref.input in ("emissiveColor", "emission_color", "emission")  # any value >= 0
        if px.min() < 0.0 or (px.max() > 1.0 and not radiance):
            self.warn(f"{material}: {ref.input} texture {ref.shown} has values outside "
                      f"{'[0, inf)' if radiance else '[0, 1]'} ({px.min():g} .. {px.max():g}); clamped")
            px = np.clip(px, 0.0, None if radiance else 1.0)
        name = f"{material}:{os.path.basename(ref.file)}"
        return self.add_texture(name, np.ascontiguousarray(px), ref.wrap, key=key)

    # -- camera and render settings ----------------------------------------

    def camera_and_resolution(self):
        from pxr import UsdRender

        settings = UsdRender.Settings.GetStageRenderSettings(self.stage)
        if not settings:
            settings = next(
                (UsdRender.Settings(p) for p in self.stage.Traverse() if p.IsA(UsdRender.Settings)), None
            )
        cam = None
        if settings:
            res = settings.GetResolutionAttr().Get(self.time)
            if res is not None:
                self.data.resolution = (int(res[0]), int(res[1]))
            targets = settings.GetCameraRel().GetForwardedTargets()
            if targets:
                cam = self.stage.GetPrimAtPath(targets[0])
                if not cam or cam not in self.cameras:
                    self.warn(f"{settings.GetPath()}: camera {targets[0]} is not a usable Camera; ignored")
                    cam = None
        if cam is None and self.cameras:
            cam = self.cameras[0]
            if len(self.cameras) > 1:
                self.warn(f"stage has {len(self.cameras)} cameras; using {cam.GetPath()} (a UsdRender camera picks one)")
        if cam is None:
            self.data.camera = framing_camera(self.data, self.data.resolution)
            if self.data.camera is None:
                self.warn("stage has no camera (and no geometry to frame)")
            else:
                self.warn("stage has no camera; rendering from a camera framing the whole stage "
                          f"({describe_framing(self.data.camera)})")
            return
        self.data.camera = self.camera(cam)

    def camera(self, prim) -> dict:
        from pxr import UsdGeom

        c, t = UsdGeom.Camera(prim), self.time

        def num(attr, what, positive=False, default=0.0):
            """A finite number from ``attr`` (a clear error naming the camera otherwise)."""
            v = attr.Get(t) if attr else None
            try:
                x = default if v is None else float(v)
            except (TypeError, ValueError):
                raise ValueError(f"camera {prim.GetPath()}: {what} is not a number ({v!r})") from None
            if not math.isfinite(x) or (positive and x <= 0.0):
                need = "a positive number" if positive else "finite"
                raise ValueError(f"camera {prim.GetPath()}: {what} must be {need}, got {x}")
            return x

        m = self.world_of(prim)
        m[:3, :3] /= np.linalg.norm(m[:3, :3], axis=0)  # unit axes: no scale in the camera
        ha = num(c.GetHorizontalApertureAttr(), "horizontalAperture", positive=True, default=20.955)
        shift = [
            num(c.GetHorizontalApertureOffsetAttr(), "horizontalApertureOffset") / ha,
            num(c.GetVerticalApertureOffsetAttr(), "verticalApertureOffset") / ha,
        ]
        if c.GetProjectionAttr().Get(t) == UsdGeom.Tokens.orthographic:
            return {
                "type": "orthographic",
                "transform": m,
                "ortho_size": ha * 0.1 * self.mpu,
                "fov_axis": "x",
                "shift": shift,
            }
        f = num(c.GetFocalLengthAttr(), "focalLength", positive=True, default=50.0)
        cam = {
            "type": "pinhole",
            "transform": m,
            "fov": math.degrees(2.0 * math.atan(ha / (2.0 * f))),
            "fov_axis": "x",
            "shift": shift,
        }
        fstop = num(c.GetFStopAttr(), "fStop")
        if fstop > 0.0:
            cam.update(
                type="thin_lens",
                focal_length=f * 0.1 * self.mpu,
                fstop=fstop,
                focus_distance=num(c.GetFocusDistanceAttr(), "focusDistance") * self.mpu,
            )
        return cam


def triangulate(counts: np.ndarray, flip: bool = False, holes=None):
    """Fan-triangulate polygons given their vertex counts (all >= 3).

    Returns ``(tri_face, corners)``: the face of each triangle [T] and, per
    triangle, the three positions in the face-vertex (corner) arrays [T, 3];
    ``flip`` reverses the winding (leftHanded meshes); faces listed in
    ``holes`` are dropped.
    """
    counts = np.asarray(counts, dtype=np.int64)
    ntri = counts - 2
    start = np.cumsum(counts) - counts
    tri_face = np.repeat(np.arange(len(counts)), ntri)
    k = np.arange(len(tri_face)) - np.repeat(np.cumsum(ntri) - ntri, ntri)
    c0 = start[tri_face]
    c1, c2 = c0 + k + 1, c0 + k + 2
    corners = np.stack([c0, c2, c1] if flip else [c0, c1, c2], axis=1)
    if holes is not None and len(holes):
        keep = np.ones(len(counts), dtype=bool)
        holes = np.asarray(holes, dtype=np.int64)
        keep[holes[(holes >= 0) & (holes < len(counts))]] = False
        sel = keep[tri_face]
        tri_face, corners = tri_face[sel], corners[sel]
    return tri_face, corners


def _arr(v, dtype) -> np.ndarray:
    """A pxr Vt array (or None) as a numpy array."""
    if v is None:
        return np.zeros(0, dtype=dtype)
    return np.asarray(v, dtype=dtype)
