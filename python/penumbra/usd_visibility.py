"""Ray visibility and light options from USD (README, "USD").

USD has no schema for per-ray-type visibility, so Penumbra reads its own attributes, on the
prim or its nearest ancestor that has them (Blender's USD export writes none of these; the
add-on's USD route authors them from Blender's Object ▸ Visibility panel before loading):

* ``penumbra:visibility:camera|diffuse|glossy|transmission|shadow`` (bool) and
  ``penumbra:holdout`` (bool) on meshes and lights; ``penumbra:shadow_catcher`` (bool) on meshes;
* lights: the standard ``inputs:shadow:enable`` (``UsdLux.ShadowAPI``, Cast Shadow), and
  ``penumbra:mis`` (bool), ``penumbra:max_bounces`` (int), ``penumbra:soft_falloff`` (bool).

``visibility`` (invisible) and ``purpose`` (guide, proxy) are applied by the loader itself.
"""

from __future__ import annotations

from typing import Optional

RAY_KINDS = ("camera", "diffuse", "glossy", "transmission", "shadow")


def _inherited(prim, name: str, time):
    """The value of attribute ``name`` on ``prim`` or its nearest ancestor that has it, or None."""
    p = prim
    while p and p.IsValid() and not p.IsPseudoRoot():
        a = p.GetAttribute(name)
        if a and a.HasAuthoredValue():
            return a.Get(time)
        p = p.GetParent()
    return None


def ray_visibility(prim, time, holdout: bool = True) -> Optional[dict]:
    """The engine's visibility dict of ``prim`` (only the keys that are off / on for holdout),
    or None when everything is visible."""
    out = {}
    for k in RAY_KINDS:
        v = _inherited(prim, f"penumbra:visibility:{k}", time)
        if v is not None and not bool(v):
            out[k] = False
    if holdout and bool(_inherited(prim, "penumbra:holdout", time) or False):
        out["holdout"] = True
    if holdout and bool(_inherited(prim, "penumbra:shadow_catcher", time) or False):
        out["shadow_catcher"] = True
    return out or None


def light_options(prim, time) -> dict:
    """The light options of a UsdLux light prim as engine light-dict keys (defaults left out)."""
    from pxr import UsdLux

    out: dict = {}
    vis = ray_visibility(prim, time, holdout=False)
    if vis:
        out["visibility"] = vis
    if prim.HasAPI(UsdLux.ShadowAPI):
        a = UsdLux.ShadowAPI(prim).GetShadowEnableAttr()
        if a and a.HasAuthoredValue() and not bool(a.Get(time)):
            out["cast_shadow"] = False
    for key, conv in (("mis", bool), ("max_bounces", int), ("soft_falloff", bool)):
        v = _inherited(prim, f"penumbra:{key}", time)
        if v is not None:
            out[key] = conv(v)
    return out
