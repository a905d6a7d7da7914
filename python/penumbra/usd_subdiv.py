"""Subdivision surfaces of USD meshes (``subdivisionScheme``), refined in numpy.

:func:`refine` applies ``level`` steps of Catmull–Clark (or bilinear) refinement to a
polygon mesh (any face sizes; after one step every face is a quad):

* face point: the mean of the face's vertices;
* edge point: interior edge (two faces) (v0 + v1 + f0 + f1) / 4; a boundary or
  non-manifold edge: its midpoint;
* vertex point: interior vertex of valence n: (F + 2R + (n − 3) P) / n (F the mean of the
  adjacent face points, R of the adjacent edge midpoints); boundary vertex: ¾ P + ⅛ (the
  two boundary neighbours), a corner (one face; USD's default ``interpolateBoundary`` =
  ``edgeAndCorner``) stays where it is (``edgeOnly`` smooths it like a boundary vertex);
  non-manifold vertices stay;
* bilinear: vertex points stay, edge points are midpoints (the same faces, finer).

Primvars follow the refinement (:meth:`Refined.primvar`): ``vertex`` (and ``varying``)
values with the same stencils as the points, ``faceVarying`` bilinearly within each face
(Catmull–Clark ``faceVaryingLinearInterpolation`` = ``all``), ``uniform`` from the parent
face, ``constant`` unchanged. Normals are recomputed from the refined mesh (USD ignores
authored normals on subdivision surfaces). Creases and corners (``creaseIndices``,
``cornerIndices``) are not built (smooth; the loader warns). ``loop`` is not built: it warns
and refines with Catmull–Clark (which also smooths triangle meshes).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

#: refinement steps for subdivision meshes when the loader is not told otherwise
DEFAULT_LEVEL = 2
#: the most steps allowed (each multiplies the faces by about 4)
MAX_LEVEL = 6
SCHEMES = ("catmullClark", "loop", "bilinear", "none")


@dataclass
class Refined:
    """A refined mesh: quads ``counts`` / ``fvi`` over ``points``; ``parent`` [faces] the
    original face of every refined face; ``stencils`` carry the primvars."""

    points: np.ndarray
    counts: np.ndarray
    fvi: np.ndarray
    parent: np.ndarray
    n_points0: int
    n_faces0: int
    n_corners0: int
    steps: list  # per step: (fvi, counts, nxt, prv, face_of_corner, corner_edge, bilinear, boundary)

    def primvar(self, data: np.ndarray, interp: str, what: str, warn: Callable[[str], None]):
        """``(values, interpolation)`` on the refined mesh for primvar ``data`` of the
        original mesh, or None (warned) when its size does not fit."""
        a = np.asarray(data, dtype=np.float64).reshape(len(data), -1)
        expected = {"vertex": self.n_points0, "varying": self.n_points0, "faceVarying": self.n_corners0,
                    "uniform": self.n_faces0}
        if interp == "constant":
            return a, interp
        if interp not in expected:
            return a, interp  # the caller warns about the mode
        if len(a) != expected[interp]:
            warn(f"{what}: {interp} needs {expected[interp]} values, found {len(a)}; ignored")
            return None
        if interp == "uniform":
            return a[self.parent], interp
        if interp in ("vertex", "varying"):
            for st in self.steps:
                a = _vertex_step(a, st)
            return a, "vertex"
        for st in self.steps:
            a = _face_varying_step(a, st)
        return a, interp


def refine(points, counts, fvi, level: int, bilinear: bool = False, boundary: str = "edgeAndCorner") -> Refined:
    """``level`` refinement steps (see module doc) of the polygon mesh (points [V, 3],
    counts [F], fvi [sum(counts)])."""
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    counts = np.asarray(counts, dtype=np.int64)
    fvi = np.asarray(fvi, dtype=np.int64)
    parent = np.arange(len(counts))
    n0 = (len(P), len(counts), len(fvi))
    steps = []
    for _ in range(int(level)):
        st = _topology(fvi, counts, len(P), bilinear, boundary)
        steps.append(st)
        P = _vertex_step(P, st)
        fvi, counts, parent = st["new_fvi"], st["new_counts"], parent[st["face_of_corner"]]
    return Refined(P, counts, fvi, parent, *n0, steps)


def _topology(fvi, counts, n_points, bilinear, boundary) -> dict:
    n_faces = len(counts)
    start = np.cumsum(counts) - counts
    face = np.repeat(np.arange(n_faces), counts)
    local = np.arange(len(fvi)) - start[face]
    nxt = start[face] + (local + 1) % counts[face]
    prv = start[face] + (local - 1) % counts[face]
    a, b = fvi, fvi[nxt]
    key = np.minimum(a, b) * n_points + np.maximum(a, b)
    ekeys, corner_edge = np.unique(key, return_inverse=True)
    corner_edge = corner_edge.reshape(-1)
    ev0, ev1 = ekeys // n_points, ekeys % n_points
    n_edges = len(ekeys)
    edge_faces = np.bincount(corner_edge, minlength=n_edges)
    interior = edge_faces == 2
    bnd_count = (np.bincount(ev0[~interior], minlength=n_points) + np.bincount(ev1[~interior], minlength=n_points))
    valence = np.bincount(ev0, minlength=n_points) + np.bincount(ev1, minlength=n_points)
    vfaces = np.bincount(fvi, minlength=n_points)
    smooth_interior = (bnd_count == 0) & (valence >= 3) & (vfaces == valence)
    smooth_boundary = (bnd_count == 2) & ~smooth_interior
    if boundary != "edgeOnly":
        smooth_boundary &= vfaces > 1  # a corner stays
    new_fvi = np.stack([fvi, n_points + corner_edge, n_points + n_edges + face, n_points + corner_edge[prv]],
                       axis=1).reshape(-1)
    return dict(fvi=fvi, counts=counts, face_of_corner=face, nxt=nxt, prv=prv, corner_edge=corner_edge,
                ev0=ev0, ev1=ev1, interior=interior, valence=valence, vfaces=vfaces,
                smooth_interior=smooth_interior, smooth_boundary=smooth_boundary, bilinear=bilinear,
                n_points=n_points, n_edges=n_edges, n_faces=n_faces,
                new_fvi=new_fvi, new_counts=np.full(len(fvi), 4, dtype=np.int64))


def _vertex_step(P: np.ndarray, st: dict) -> np.ndarray:
    """One refinement step of per-vertex values [V, k] → [V + E + F, k]."""
    fvi, face, ce = st["fvi"], st["face_of_corner"], st["corner_edge"]
    ev0, ev1, k = st["ev0"], st["ev1"], P.shape[1]
    fp = np.zeros((st["n_faces"], k))
    np.add.at(fp, face, P[fvi])
    fp /= st["counts"][:, None]
    mid = 0.5 * (P[ev0] + P[ev1])
    if st["bilinear"]:
        return np.concatenate([P, mid, fp])
    fsum = np.zeros((st["n_edges"], k))
    np.add.at(fsum, ce, fp[face])
    inner = st["interior"][:, None]
    ep = np.where(inner, 0.25 * (P[ev0] + P[ev1] + fsum), mid)
    V = P.copy()
    n = st["valence"].astype(np.float64)
    si = st["smooth_interior"]
    if si.any():
        F = np.zeros_like(P)
        np.add.at(F, fvi, fp[face])
        R = np.zeros_like(P)
        np.add.at(R, ev0, mid)
        np.add.at(R, ev1, mid)
        nn = n[si][:, None]
        F_mean = F[si] / st["vfaces"][si][:, None]
        R_mean = R[si] / nn
        V[si] = (F_mean + 2.0 * R_mean + (nn - 3.0) * P[si]) / nn
    sb = st["smooth_boundary"]
    if sb.any():
        nb = np.zeros_like(P)
        b = ~st["interior"]
        np.add.at(nb, ev0[b], P[ev1[b]])
        np.add.at(nb, ev1[b], P[ev0[b]])
        V[sb] = 0.75 * P[sb] + 0.125 * nb[sb]
    return np.concatenate([V, ep, fp])


def _face_varying_step(U: np.ndarray, st: dict) -> np.ndarray:
    """One bilinear step of per-corner values [C, k] → [4C, k] (the children's corners)."""
    face, nxt, prv = st["face_of_corner"], st["nxt"], st["prv"]
    mean = np.zeros((st["n_faces"], U.shape[1]))
    np.add.at(mean, face, U)
    mean /= st["counts"][:, None]
    return np.stack([U, 0.5 * (U + U[nxt]), mean[face], 0.5 * (U[prv] + U)], axis=1).reshape(-1, U.shape[1])


def vertex_normals(points: np.ndarray, counts: np.ndarray, fvi: np.ndarray) -> np.ndarray:
    """Smooth per-vertex normals [V, 3] of a polygon mesh: the sum of the area vectors of the
    faces around each vertex (Newell's formula per face), normalised."""
    P = np.asarray(points, dtype=np.float64)
    start = np.cumsum(counts) - counts
    face = np.repeat(np.arange(len(counts)), counts)
    local = np.arange(len(fvi)) - start[face]
    nxt = start[face] + (local + 1) % counts[face]
    cross = np.cross(P[fvi], P[fvi[nxt]])
    area = np.zeros((len(counts), 3))
    np.add.at(area, face, cross)
    n = np.zeros_like(P)
    np.add.at(n, fvi, area[face])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(length > 0, n / np.where(length > 0, length, 1.0), np.array([0.0, 0.0, 1.0]))


def scheme_of(mesh, time, warn: Callable[[str], None], path: str, level: int) -> tuple[int, bool]:
    """``(steps, bilinear)`` for UsdGeom.Mesh ``mesh``: 0 steps for ``none`` or an unauthored
    scheme (USD's fallback is catmullClark, but usdview's default complexity draws such meshes
    as their cage, and most exporters write ``none`` for plain meshes); warns about what is
    approximated."""
    attr = mesh.GetSubdivisionSchemeAttr()
    if not attr.HasAuthoredValue():
        return 0, False
    scheme = str(attr.Get(time))
    if scheme == "none" or level <= 0:
        return 0, False
    if scheme not in SCHEMES:
        warn(f"{path}: subdivisionScheme {scheme!r} is not one of {', '.join(SCHEMES)}; not subdivided")
        return 0, False
    if scheme == "loop":
        warn(f"{path}: loop subdivision is not built yet; refined with Catmull–Clark instead")
    if scheme != "bilinear":
        creases = mesh.GetCreaseIndicesAttr().Get(time)
        corners = mesh.GetCornerIndicesAttr().Get(time)
        if (creases is not None and len(creases)) or (corners is not None and len(corners)):
            warn(f"{path}: subdivision creases / corners are not built yet; subdivided smooth")
    return min(int(level), MAX_LEVEL), scheme == "bilinear"


def boundary_of(mesh, time, warn, path: str) -> str:
    v = mesh.GetInterpolateBoundaryAttr().Get(time) if mesh.GetInterpolateBoundaryAttr() else None
    v = str(v) if v else "edgeAndCorner"
    if v == "none":
        warn(f"{path}: interpolateBoundary 'none' is not built yet; boundaries interpolated (edgeAndCorner)")
        return "edgeAndCorner"
    return v


def subdivide(mesh, time, points, counts, fvi, level: int, warn, path: str) -> Optional[Refined]:
    """The refined mesh of ``mesh`` (a UsdGeom.Mesh) at ``level`` steps, or None when it is
    not a subdivision mesh (or ``level`` is 0)."""
    steps, bilinear = scheme_of(mesh, time, warn, path, level)
    if steps == 0:
        return None
    n_faces = len(counts) * 4 ** steps if steps else len(counts)
    if n_faces > 50_000_000:
        warn(f"{path}: {steps} subdivision steps would make {n_faces} faces; not subdivided")
        return None
    return refine(points, counts, fvi, steps, bilinear, boundary_of(mesh, time, warn, path))
