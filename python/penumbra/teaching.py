"""Teaching views built on the engine's own settings.

``bdpt_pyramid`` renders each (s, t) strategy of bidirectional path tracing
as its own image — Veach's pyramid — with the MIS weights of the full render
(or unweighted), using the same seed, so the weighted images add up to the
full ``bdpt`` image.
"""

from __future__ import annotations

import numpy as np

from . import render


def bdpt_pyramid(scene, max_length: int = 4, *, weighted: bool = True, settings=None, **kwargs):
    """Render every strategy (s, t) with s + t - 1 = path length <= ``max_length``.

    Returns ``{(s, t): image f32[H,W,4]}``; ``kwargs`` go to ``penumbra.render``
    (size, spp, seed, crop, ...). With ``weighted`` the images carry their MIS
    weights and sum to the full render of paths up to ``max_length``.
    """
    if max_length < 1:
        raise ValueError(f"max_length must be >= 1, got {max_length}")
    base = dict(settings or {})
    base["max_depth"] = max_length
    out = {}
    for length in range(1, max_length + 1):
        for t in range(1, length + 2):
            s = length + 1 - t
            st = dict(base, only_s=s, only_t=t, unweighted=not weighted)
            out[(s, t)] = render(scene, "bdpt", settings=st, **kwargs).image
    return out


def pyramid_sheet(images: dict) -> np.ndarray:
    """Arrange pyramid images in rows by path length (for a single PNG)."""
    lengths = sorted({s + t - 1 for (s, t) in images})
    first = next(iter(images.values()))
    h, w = first.shape[:2]
    cols = max(len([k for k in images if k[0] + k[1] - 1 == L]) for L in lengths)
    sheet = np.zeros((h * len(lengths), w * cols, 4), np.float32)
    sheet[..., 3] = 1.0
    for r, L in enumerate(lengths):
        row = sorted((k for k in images if k[0] + k[1] - 1 == L), key=lambda k: k[0])
        off = (cols - len(row)) * w // 2
        for c, k in enumerate(row):
            sheet[r * h:(r + 1) * h, off + c * w:off + (c + 1) * w] = images[k]
    return sheet


def pbgi_raster(scene, pixel, *, settings=None, coverage: bool = False, path=None, **kwargs):
    """The micro-raster point-based GI draws at the first hit of ``pixel`` (x, y from the top).

    Renders ``pbgi`` at 1 spp with ``raster_x``/``raster_y`` set and returns
    ``(image f32[2r,2r,3], info)``: the hemicube unfolded as a cross (the top face
    in the middle, the half side faces around it, the horizon outside), each pixel
    its coverage-weighted radiance (or its coverage with ``coverage=True``); ``info``
    holds the gathered irradiance, the occlusion and the element counts. With ``path``
    (``.png``/``.exr``) the image is written there too. ``kwargs`` go to
    ``penumbra.render`` (size, seed, ...).
    """
    x, y = (int(v) for v in pixel)
    st = dict(settings or {}, raster_x=x, raster_y=y)
    kwargs.setdefault("spp", 1)
    res = render(scene, "pbgi", settings=st, **kwargs)
    info = res.report["method_stats"].get("raster")
    if not info:
        raise ValueError(f"pixel {pixel}: the camera ray sees no surface")
    n = info["size"]
    if coverage:
        img = np.repeat(np.asarray(info["coverage"], np.float32).reshape(n, n, 1), 3, axis=2)
    else:
        img = np.asarray(info["radiance"], np.float32).reshape(n, n, 3)
    if path is not None:
        from . import write_exr, write_png

        rgba = np.concatenate([img, np.ones((n, n, 1), np.float32)], axis=2)
        (write_exr if str(path).endswith(".exr") else write_png)(str(path), rgba)
    return img, {k: v for k, v in info.items() if k not in ("radiance", "coverage")}
