"""Blender's ray visibility, holdout, light options and film settings → the engine's dicts,
in one place for both scene transfers (``bpy``: passed to ``add_instance`` / ``add_light`` /
``set_film``; ``USD``: authored as ``penumbra:*`` attributes on the exported stage, which
:mod:`penumbra.usd_visibility` reads back as the CLI does).

Sources (Blender 5.0 names): Object ▸ Visibility ▸ Ray Visibility ``visible_camera``,
``visible_diffuse``, ``visible_glossy``, ``visible_transmission``, ``visible_shadow``, and
``is_holdout``; Light ▸ ``use_shadow`` (Cast Shadow), ``use_soft_falloff``, and Cycles'
``light.cycles.use_multiple_importance_sampling`` / ``max_bounces`` (when Cycles is
registered); Film ▸ ``render.film_transparent``, ``render.filter_size`` with Penumbra's
``pixel_filter`` (Blackman–Harris or box).
"""

from __future__ import annotations

from typing import Optional

RAY_KINDS = ("camera", "diffuse", "glossy", "transmission", "shadow")
#: A light object's panel has no shadow toggle (Cast Shadow is the light's own).
LIGHT_RAY_KINDS = ("camera", "diffuse", "glossy", "transmission")


def object_visibility(obj) -> Optional[dict]:
    """The engine's instance visibility dict (only what is off, and holdout), None when all is on."""
    out = {k: False for k in RAY_KINDS if not getattr(obj, f"visible_{k}", True)}
    if getattr(obj, "is_holdout", False):
        out["holdout"] = True
    if getattr(obj, "is_shadow_catcher", False):
        out["shadow_catcher"] = True
    return out or None


def light_options(obj) -> dict:
    """The engine's light-option keys for a light object (defaults left out)."""
    light = obj.data
    out: dict = {}
    vis = {k: False for k in LIGHT_RAY_KINDS if not getattr(obj, f"visible_{k}", True)}
    if vis:
        out["visibility"] = vis
    if not getattr(light, "use_shadow", True):
        out["cast_shadow"] = False
    if light.type in ("POINT", "SPOT") and getattr(light, "use_soft_falloff", True):
        out["soft_falloff"] = True  # Blender's default; the engine's is a plain sphere
    cyc = getattr(light, "cycles", None)
    if cyc is not None:
        if not getattr(cyc, "use_multiple_importance_sampling", True):
            out["mis"] = False
        mb = getattr(cyc, "max_bounces", 1024)
        if mb < 1024:
            out["max_bounces"] = int(mb)
    return out


def film_dict(scene) -> dict:
    """Film ▸ Transparent and Filter Size (Blender's own), Penumbra's Pixel Filter."""
    r = scene.render
    kind = getattr(getattr(scene, "penumbra", None), "pixel_filter", "BLACKMAN_HARRIS")
    return {"transparent": bool(r.film_transparent),
            "filter": "box" if kind == "BOX" else "blackman_harris",
            "filter_width": float(min(max(getattr(r, "filter_size", 1.5), 0.01), 16.0))}


def author_usd(path: str, warn) -> None:
    """Write the ``penumbra:*`` visibility and light-option attributes of every exported object
    into the USD file at ``path`` (Blender's exporter writes none), found by the exporter's
    ``userProperties:blender:object_name``."""
    import bpy
    from pxr import Sdf, Usd, UsdLux

    stage = Usd.Stage.Open(path)
    changed = False
    for prim in stage.Traverse():
        a = prim.GetAttribute("userProperties:blender:object_name")
        if not a or not a.HasAuthoredValue():
            continue
        obj = bpy.data.objects.get(a.Get())
        if obj is None:
            continue
        if obj.type == "LIGHT":
            opts = light_options(obj)
            vis = opts.pop("visibility", {})
        else:
            opts = {}
            vis = object_visibility(obj) or {}
        holdout = vis.pop("holdout", False)
        if vis.pop("shadow_catcher", False):
            prim.CreateAttribute("penumbra:shadow_catcher", Sdf.ValueTypeNames.Bool).Set(True)
            changed = True
        for k, v in vis.items():
            prim.CreateAttribute(f"penumbra:visibility:{k}", Sdf.ValueTypeNames.Bool).Set(bool(v))
            changed = True
        if holdout:
            prim.CreateAttribute("penumbra:holdout", Sdf.ValueTypeNames.Bool).Set(True)
            changed = True
        for k, v in opts.items():
            if k == "cast_shadow":
                for child in Usd.PrimRange(prim):
                    if child.IsA(UsdLux.BoundableLightBase) or child.IsA(UsdLux.NonboundableLightBase):
                        UsdLux.ShadowAPI.Apply(child).CreateShadowEnableAttr().Set(bool(v))
                continue
            kind = Sdf.ValueTypeNames.Int if k == "max_bounces" else Sdf.ValueTypeNames.Bool
            prim.CreateAttribute(f"penumbra:{k}", kind).Set(v)
        changed = changed or bool(opts)
    if changed:
        stage.Save()
