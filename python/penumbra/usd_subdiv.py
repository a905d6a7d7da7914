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
values with the same stencils as the points; ``faceVarying`` ones, as USD's
``faceVaryingLinearInterpolation`` says: ``all`` bilinearly within each face, otherwise (the
default ``cornersPlus1``, ``cornersOnly``, ``cornersPlus2``, ``boundaries``) by Catmull–Clark on
their own topology — corners of one vertex with equal values share a face-varying vertex, seams
are boundaries with the crease rule, an island's corners stay (``none``: they are smoothed too;
the ``Plus`` variants' extra sharpening at seam junctions is the corner rule for three or more
seams); Loop and bilinear meshes interpolate them bilinearly. ``uniform`` from the parent face,
``constant`` unchanged. Normals are recomputed from the refined mesh (USD ignores
authored normals on subdivision surfaces). Semi-sharp creases and corners (``creaseIndices`` /
``creaseLengths`` / ``creaseSharpnesses``, ``cornerIndices`` / ``cornerSharpnesses``; ≥ 10 is
infinitely sharp) as DeRose et al. 1998: an edge of sharpness s ≥ 1 splits at its midpoint and
its two halves have s − 1; a vertex on two sharp edges takes the crease rule ¾ P + ⅛ (the two
crease neighbours), on three or more (or a corner) it stays; fractional sharpness blends the
smooth and the sharp rule. Boundary edges are infinitely sharp creases. ``loop`` is not
built here: triangle meshes go to :mod:`penumbra.usd_subdiv_loop`; a ``loop`` mesh with other
polygons warns and is refined with Catmull–Clark.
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
    steps: list  # per step: the topology dict its stencils use
    #: faceVarying primvars: "all" = bilinear per face; otherwise (USD's faceVaryingLinearInterpolation
    #: cornersOnly / cornersPlus1 / cornersPlus2 / boundaries / none) smooth on their own topology
    fvar: str = "all"
    cage: tuple = ()  # (counts, fvi) of the original mesh, for smooth faceVarying primvars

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
                a = st["vstep"](a, st)
            return a, "vertex"
        if self.fvar != "all" and self.cage and self.steps and "vstep" in self.steps[0] \
                and self.steps[0].get("kind") != "loop" and not self.steps[0]["bilinear"]:
            return self._smooth_face_varying(a), interp
        for st in self.steps:
            a = st["fvstep"](a, st)
        return a, interp

    def _smooth_face_varying(self, a: np.ndarray) -> np.ndarray:
        """Catmull–Clark on the primvar's own topology: corners of one vertex with equal values
        share a face-varying vertex, so seams are boundaries (crease rule) and the corners of a
        face-varying island stay (``none``: smoothed too)."""
        counts, fvi = self.cage
        rows = np.concatenate([fvi[:, None].astype(np.float64), a], axis=1)
        uniq, ids = np.unique(rows, axis=0, return_inverse=True)
        r = refine(uniq[:, 1:], counts, ids.reshape(-1), len(self.steps),
                   boundary="edgeOnly" if self.fvar == "none" else "edgeAndCorner")
        return r.points[r.fvi]


def refine(points, counts, fvi, level: int, bilinear: bool = False, boundary: str = "edgeAndCorner",
           creases: Optional[dict] = None, corners: Optional[dict] = None) -> Refined:
    """``level`` refinement steps (see module doc) of the polygon mesh (points [V, 3],
    counts [F], fvi [sum(counts)]). ``creases`` {(v0, v1): sharpness} and ``corners``
    {v: sharpness}: semi-sharp creases (``math.inf`` or ≥ 10: infinitely sharp)."""
    P = np.asarray(points, dtype=np.float64)
    P = P.reshape(-1, 3) if P.ndim == 1 else P
    counts = np.asarray(counts, dtype=np.int64)
    fvi = np.asarray(fvi, dtype=np.int64)
    cage = (counts, fvi)
    parent = np.arange(len(counts))
    n0 = (len(P), len(counts), len(fvi))
    sharp = _edge_table(creases or {}, len(P))
    vsharp = np.zeros(len(P))
    for v, x in (corners or {}).items():
        vsharp[int(v)] = _sharpness(x)
    steps = []
    for _ in range(int(level)):
        st = _topology(fvi, counts, len(P), bilinear, boundary, sharp, vsharp)
        steps.append(st)
        P = _vertex_step(P, st)
        fvi, counts, parent = st["new_fvi"], st["new_counts"], parent[st["child_parent"]]
        sharp, vsharp = st["child_sharp"], st["child_vsharp"]
    return Refined(P, counts, fvi, parent, *n0, steps, cage=cage)


def _sharpness(x) -> float:
    x = float(x)
    return np.inf if x >= 10.0 else max(x, 0.0)


def _edge_table(creases: dict, n_points: int):
    """Sorted edge keys (min · N + max) and their sharpness."""
    if not creases:
        return np.zeros(0, np.int64), np.zeros(0)
    keys = np.array([min(a, b) * n_points + max(a, b) for a, b in creases], dtype=np.int64)
    vals = np.array([_sharpness(x) for x in creases.values()])
    order = np.argsort(keys)
    return keys[order], vals[order]


def _topology(fvi, counts, n_points, bilinear, boundary, sharp, vsharp) -> dict:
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
    # edge sharpness: authored creases; boundary and non-manifold edges are infinitely sharp
    se = np.zeros(n_edges)
    keys, vals = sharp
    if len(keys):
        i = np.clip(np.searchsorted(keys, ekeys), 0, len(keys) - 1)
        hit = keys[i] == ekeys
        se[hit] = vals[i[hit]]
    authored = se.copy()
    se[~interior] = np.inf
    is_sharp = se > 0
    n_sharp = np.bincount(ev0[is_sharp], minlength=n_points) + np.bincount(ev1[is_sharp], minlength=n_points)
    sum_sharp = np.zeros(n_points)
    finite = np.where(np.isinf(se), 1e30, se)
    np.add.at(sum_sharp, ev0[is_sharp], finite[is_sharp])
    np.add.at(sum_sharp, ev1[is_sharp], finite[is_sharp])
    valence = np.bincount(ev0, minlength=n_points) + np.bincount(ev1, minlength=n_points)
    vfaces = np.bincount(fvi, minlength=n_points)
    bnd = np.bincount(ev0[~interior], minlength=n_points) + np.bincount(ev1[~interior], minlength=n_points)
    vs = vsharp.copy()
    if boundary != "edgeOnly":
        vs[(bnd > 0) & (vfaces == 1)] = np.inf  # a boundary corner stays
    # rules: 0 smooth, 1 crease, 2 corner; blend = how much of the sharp rule (fractional sharpness)
    rule = np.where(n_sharp >= 3, 2, np.where(n_sharp == 2, 1, 0))
    blend = np.where(n_sharp > 0, np.minimum(sum_sharp / np.maximum(n_sharp, 1), 1.0), 0.0)
    corner = vs > 0
    rule = np.where(corner, 2, rule)
    blend = np.where(corner, np.minimum(np.maximum(vs, blend * (rule == 2)), 1.0), blend)
    rule = np.where((rule == 0) | (blend > 0), rule, 0)
    smooth_ok = (bnd == 0) & (valence >= 3) & (vfaces == valence)
    # a vertex without a valid smooth rule takes its sharp rule fully (or stays)
    blend = np.where(~smooth_ok & (rule > 0), 1.0, blend)
    rule = np.where(~smooth_ok & (rule == 0), 2, rule)
    blend = np.where(~smooth_ok & (rule == 2), 1.0, blend)
    new_fvi = np.stack([fvi, n_points + corner_edge, n_points + n_edges + face, n_points + corner_edge[prv]],
                       axis=1).reshape(-1)
    # the children of a semi-sharp edge are one less sharp
    n_new = n_points + n_edges + n_faces
    keep = authored > 1.0
    e = np.flatnonzero(keep)
    mid_index = n_points + e
    child_keys = np.concatenate([np.minimum(ev0[e], mid_index) * n_new + np.maximum(ev0[e], mid_index),
                                 np.minimum(ev1[e], mid_index) * n_new + np.maximum(ev1[e], mid_index)])
    child_vals = np.tile(authored[e] - 1.0, 2)
    order = np.argsort(child_keys)
    child_vsharp = np.zeros(n_new)
    child_vsharp[:n_points] = np.maximum(vsharp - 1.0, 0.0)
    return dict(fvi=fvi, counts=counts, face_of_corner=face, nxt=nxt, prv=prv, corner_edge=corner_edge,
                ev0=ev0, ev1=ev1, interior=interior, valence=valence, vfaces=vfaces, edge_sharpness=se,
                is_sharp=is_sharp, rule=rule, blend=blend, smooth_ok=smooth_ok, bilinear=bilinear,
                n_points=n_points, n_edges=n_edges, n_faces=n_faces,
                new_fvi=new_fvi, new_counts=np.full(len(fvi), 4, dtype=np.int64),
                child_sharp=(child_keys[order], child_vals[order]), child_vsharp=child_vsharp,
                child_parent=face, vstep=_vertex_step, fvstep=_face_varying_step)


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
    se = st["edge_sharpness"][:, None]
    smooth_ep = np.where(st["interior"][:, None], 0.25 * (P[ev0] + P[ev1] + fsum), mid)
    t = np.minimum(se, 1.0)
    ep = smooth_ep + t * (mid - smooth_ep)
    V = P.copy()
    si = st["smooth_ok"]
    if si.any():
        F = np.zeros_like(P)
        np.add.at(F, fvi, fp[face])
        R = np.zeros_like(P)
        np.add.at(R, ev0, mid)
        np.add.at(R, ev1, mid)
        nn = st["valence"][si].astype(np.float64)[:, None]
        V[si] = (F[si] / st["vfaces"][si][:, None] + 2.0 * R[si] / nn + (nn - 3.0) * P[si]) / nn
    rule, w = st["rule"], st["blend"][:, None]
    cr = rule == 1
    if cr.any():
        nb = np.zeros_like(P)
        b = st["is_sharp"]
        np.add.at(nb, ev0[b], P[ev1[b]])
        np.add.at(nb, ev1[b], P[ev0[b]])
        crease = 0.75 * P + 0.125 * nb
        V[cr] = V[cr] + w[cr] * (crease[cr] - V[cr])
    co = rule == 2
    V[co] = V[co] + w[co] * (P[co] - V[co])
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
    if str(mesh.GetSubdivisionSchemeAttr().Get(time)) == "loop":
        from .usd_subdiv_loop import refine_loop

        if (np.asarray(counts) == 3).all():
            if read_creases(mesh, time, warn, path, len(points)) != ({}, {}):
                warn(f"{path}: creases on a loop subdivision surface are not built yet; subdivided smooth")
            return refine_loop(points, counts, fvi, steps, boundary_of(mesh, time, warn, path))
        warn(f"{path}: loop subdivision needs triangles (the mesh has other polygons); refined with "
             "Catmull–Clark instead")
    n_faces = len(counts) * 4 ** steps if steps else len(counts)
    if n_faces > 50_000_000:
        warn(f"{path}: {steps} subdivision steps would make {n_faces} faces; not subdivided")
        return None
    creases, corners = ({}, {}) if bilinear else read_creases(mesh, time, warn, path, len(points))
    r = refine(points, counts, fvi, steps, bilinear, boundary_of(mesh, time, warn, path), creases, corners)
    attr = mesh.GetFaceVaryingLinearInterpolationAttr()
    r.fvar = str(attr.Get(time)) if attr and attr.Get(time) else "cornersPlus1"
    return r


def read_creases(mesh, time, warn, path: str, n_points: int) -> tuple[dict, dict]:
    """``({(v0, v1): sharpness}, {v: sharpness})`` from ``creaseIndices`` / ``creaseLengths`` /
    ``creaseSharpnesses`` (one per crease or one per crease edge) and ``cornerIndices`` /
    ``cornerSharpnesses``; inconsistent data is one warning and ignored."""
    def arr(attr, dtype):
        v = attr.Get(time) if attr else None
        return np.zeros(0, dtype) if v is None else np.asarray(v, dtype)

    creases, corners = {}, {}
    idx = arr(mesh.GetCreaseIndicesAttr(), np.int64)
    lengths = arr(mesh.GetCreaseLengthsAttr(), np.int64)
    sharp = arr(mesh.GetCreaseSharpnessesAttr(), np.float64)
    if len(idx) or len(lengths):
        n_edges = int(np.sum(np.maximum(lengths - 1, 0)))
        if (lengths < 2).any() or lengths.sum() != len(idx) or len(sharp) not in (len(lengths), n_edges) \
                or (len(idx) and (idx.min() < 0 or idx.max() >= n_points)) or not np.isfinite(sharp).all():
            warn(f"{path}: creaseIndices / creaseLengths / creaseSharpnesses do not fit together "
                 f"({len(idx)} indices, lengths summing to {int(lengths.sum())}, {len(sharp)} sharpnesses); "
                 "creases ignored")
        else:
            per_edge = len(sharp) == n_edges and len(sharp) != len(lengths)
            pos, e = 0, 0
            for c, n in enumerate(lengths):
                chain = idx[pos:pos + n]
                for i in range(n - 1):
                    creases[(int(chain[i]), int(chain[i + 1]))] = float(sharp[e] if per_edge else sharp[c])
                    e += 1
                pos += n
    cidx = arr(mesh.GetCornerIndicesAttr(), np.int64)
    csharp = arr(mesh.GetCornerSharpnessesAttr(), np.float64)
    if len(cidx):
        if len(csharp) != len(cidx) or cidx.min() < 0 or cidx.max() >= n_points or not np.isfinite(csharp).all():
            warn(f"{path}: cornerIndices / cornerSharpnesses do not fit together ({len(cidx)} indices, "
                 f"{len(csharp)} sharpnesses); corners ignored")
        else:
            corners = {int(v): float(x) for v, x in zip(cidx, csharp)}
    return creases, corners
