"""Loop subdivision of triangle meshes (USD ``subdivisionScheme = "loop"``), in numpy.

Each step splits every triangle into four (its corners and the three edge points):

* edge point: interior edge 3/8 (v0 + v1) + 1/8 (the two opposite vertices); boundary or
  non-manifold edge: its midpoint;
* vertex point: interior vertex of valence n: (1 − n β) P + β Σ neighbours with Loop's
  β = (5/8 − (3/8 + ¼ cos 2π/n)²) / n; boundary vertex ¾ P + ⅛ (its two boundary
  neighbours); a corner (one face, ``edgeAndCorner``) and non-manifold vertices stay.

Primvars as :mod:`penumbra.usd_subdiv` (vertex ones with these stencils, faceVarying
bilinearly per triangle, uniform from the parent). Creases are not built for Loop.
"""

from __future__ import annotations

import numpy as np

from .usd_subdiv import Refined


def refine_loop(points, counts, fvi, level: int, boundary: str = "edgeAndCorner") -> Refined:
    """``level`` Loop steps of the triangle mesh (points [V, 3], counts all 3, fvi [3F])."""
    P = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    counts = np.asarray(counts, dtype=np.int64)
    fvi = np.asarray(fvi, dtype=np.int64)
    if not (counts == 3).all():
        raise ValueError("Loop subdivision needs a triangle mesh")
    n0 = (len(P), len(counts), len(fvi))
    parent = np.arange(len(counts))
    steps = []
    for _ in range(int(level)):
        st = _topology(fvi, len(P), boundary)
        steps.append(st)
        P = _vertex_step(P, st)
        fvi, counts, parent = st["new_fvi"], st["new_counts"], parent[st["child_parent"]]
    return Refined(P, counts, fvi, parent, *n0, steps)


def _topology(fvi, n_points, boundary) -> dict:
    tri = fvi.reshape(-1, 3)
    n_faces = len(tri)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    # corner k of a triangle owns the edge (v_k, v_k+1); its opposite vertex is v_k+2
    e0 = np.stack([a, b, c], axis=1).reshape(-1)
    e1 = np.stack([b, c, a], axis=1).reshape(-1)
    opp = np.stack([c, a, b], axis=1).reshape(-1)
    key = np.minimum(e0, e1) * n_points + np.maximum(e0, e1)
    ekeys, corner_edge = np.unique(key, return_inverse=True)
    corner_edge = corner_edge.reshape(-1)
    n_edges = len(ekeys)
    ev0, ev1 = ekeys // n_points, ekeys % n_points
    edge_faces = np.bincount(corner_edge, minlength=n_edges)
    interior = edge_faces == 2
    valence = np.bincount(ev0, minlength=n_points) + np.bincount(ev1, minlength=n_points)
    vfaces = np.bincount(fvi, minlength=n_points)
    bnd = np.bincount(ev0[~interior], minlength=n_points) + np.bincount(ev1[~interior], minlength=n_points)
    smooth = (bnd == 0) & (valence >= 3) & (vfaces == valence)
    crease = bnd == 2
    if boundary != "edgeOnly":
        crease &= vfaces > 1
    ce = corner_edge.reshape(-1, 3)
    m_ab, m_bc, m_ca = n_points + ce[:, 0], n_points + ce[:, 1], n_points + ce[:, 2]
    new = np.stack([np.stack([a, m_ab, m_ca], 1), np.stack([b, m_bc, m_ab], 1),
                    np.stack([c, m_ca, m_bc], 1), np.stack([m_ab, m_bc, m_ca], 1)], axis=1)
    return dict(kind="loop", fvi=fvi, corner_edge=corner_edge, opp=opp, ev0=ev0, ev1=ev1, interior=interior,
                valence=valence, smooth=smooth, crease=crease, n_points=n_points, n_edges=n_edges,
                n_faces=n_faces, new_fvi=new.reshape(-1), new_counts=np.full(4 * n_faces, 3, np.int64),
                child_parent=np.repeat(np.arange(n_faces), 4), vstep=_vertex_step, fvstep=_face_varying_step)


def _vertex_step(P: np.ndarray, st: dict) -> np.ndarray:
    ev0, ev1, ce, opp = st["ev0"], st["ev1"], st["corner_edge"], st["opp"]
    mid = 0.5 * (P[ev0] + P[ev1])
    osum = np.zeros((st["n_edges"], P.shape[1]))
    np.add.at(osum, ce, P[opp])
    ep = np.where(st["interior"][:, None], 0.375 * (P[ev0] + P[ev1]) + 0.125 * osum, mid)
    V = P.copy()
    s = st["smooth"]
    if s.any():
        nsum = np.zeros_like(P)
        np.add.at(nsum, ev0, P[ev1])
        np.add.at(nsum, ev1, P[ev0])
        n = st["valence"][s].astype(np.float64)
        beta = (0.625 - (0.375 + 0.25 * np.cos(2.0 * np.pi / n)) ** 2) / n
        V[s] = (1.0 - n * beta)[:, None] * P[s] + beta[:, None] * nsum[s]
    c = st["crease"]
    if c.any():
        nb = np.zeros_like(P)
        b = ~st["interior"]
        np.add.at(nb, ev0[b], P[ev1[b]])
        np.add.at(nb, ev1[b], P[ev0[b]])
        V[c] = 0.75 * P[c] + 0.125 * nb[c]
    return np.concatenate([V, ep])


def _face_varying_step(U: np.ndarray, st: dict) -> np.ndarray:
    """Per-corner values [3F, k] → [12F, k], bilinear within each triangle."""
    t = U.reshape(-1, 3, U.shape[1])
    ua, ub, uc = t[:, 0], t[:, 1], t[:, 2]
    ab, bc, ca = 0.5 * (ua + ub), 0.5 * (ub + uc), 0.5 * (uc + ua)
    out = np.stack([np.stack([ua, ab, ca], 1), np.stack([ub, bc, ab], 1),
                    np.stack([uc, ca, bc], 1), np.stack([ab, bc, ca], 1)], axis=1)
    return out.reshape(-1, U.shape[1])
