"""USD materials → engine material dicts (used by :mod:`penumbra.usd`).

A Material is read from, in this order of preference:

1. its MaterialX surface (``outputs:mtlx:surface``, or a MaterialX shader on
   ``outputs:surface``): ``ND_open_pbr_surface_surfaceshader`` (OpenPBR; what
   Blender 5 writes next to UsdPreviewSurface when "MaterialX network" is on),
   ``ND_standard_surface_surfaceshader`` (Autodesk Standard Surface) or
   ``ND_UsdPreviewSurface_surfaceshader``;
   or a generic ``ND_surface`` of diffuse / emission closures (Blender's Diffuse BSDF and
   Emission shader; :mod:`penumbra.materials_usd_surface`);
2. its ``UsdPreviewSurface``.

Both lead to one intermediate :class:`Surface` (Blender-Principled-like
parameters) that becomes the simplest engine dict that renders it:
``conductor`` (fully metallic, no coat), ``dielectric`` (full transmission, not
metallic, no coat), ``diffuse`` (no specular at all) or else ``principled``.

Mapping (OpenPBR → engine; Standard Surface names in brackets):

* base_weight·base_color [base·base_color] → ``base_color`` (clamped to ≤ 1);
  base_metalness [metalness] → ``metallic``; specular_roughness → ``roughness``;
  specular_ior [specular_IOR] → ``ior``; specular_roughness_anisotropy
  [specular_anisotropy] → ``anisotropic``;
* specular_weight [specular] → ``specular_ior_level`` = weight / 2. Blender's
  exporter writes specular_weight = 2 × Specular IOR Level (level 0.5 ↔ weight 1),
  so this inverts it exactly; for other sources it is the usual approximation
  (both scale F0 linearly for small F0);
* transmission_weight [transmission] → ``transmission``; for a ``dielectric``,
  transmission_color becomes ``transmission_color`` = √colour per crossing (a
  closed object, entered and left, is tinted by the colour once; thin-walled: the
  colour itself), matching the engine's principled, which tints by √base_color
  per crossing. Blender writes transmission_color = base_color;
* coat_weight [coat], coat_roughness, coat_ior [coat_IOR] → ``coat``,
  ``coat_roughness``, ``coat_ior``;
* emission_luminance·emission_color [emission·emission_color] → ``emission``.
  Units: OpenPBR calls emission_luminance nits (cd/m²); like UsdLux intensity,
  it is read as 1 nit = 1 W/(m²·sr) of engine radiance (no 683 lm/W photometric
  factor). Blender 5.0.1 writes emission_luminance = Emission Strength and
  emission_color = Emission Color, and in Cycles strength × colour is the
  radiance, so this renders as Blender does;
* geometry_opacity [opacity, mean of the colour] → ``alpha`` (cut-out coverage);
  geometry_thin_walled [thin_walled] → ``thin_walled`` (dielectric only).

UsdPreviewSurface: diffuseColor → ``base_color``, emissiveColor → ``emission``
(Blender writes colour × strength), ``opacity`` → ``alpha`` (coverage, never
glass; with ``opacityThreshold`` > 0 it is 0 below the threshold and 1 above). It
becomes ``principled`` (metallic, roughness, ior, clearcoat → coat) when
``metallic`` > 0, ``clearcoat`` > 0, or ``roughness`` / ``ior`` are authored with
a non-default value (0.5 / 1.5); otherwise ``diffuse``: a preview surface that
only sets a colour is read as Lambert, which is what such files mean. Blender's
non-standard ``inputs:specular`` is its Specular IOR Level. In the specular
workflow (``useSpecularWorkflow`` = 1) a black ``specularColor`` means no
specular (``diffuse``); otherwise its mean sets ``specular_ior_level``.

Base colour textures: a ``UsdUVTexture`` (outputs rgb / r / g / b / a; ``wrapS`` / ``wrapT``,
``sourceColorSpace``, ``scale`` / ``bias``, ``fallback``; ``st`` from a ``UsdPrimvarReader_float2``)
or a MaterialX ``ND_image_*`` / ``ND_tiledimage_*`` node (``uaddressmode`` / ``vaddressmode``,
the file's ``colorSpace``, ``texcoord`` from ``ND_texcoord_vector2`` / ``ND_geompropvalue_vector2``),
reached from ``diffuseColor`` / ``base_color`` directly or through NodeGraphs and
constant / dot / convert nodes, becomes a :class:`TextureRef`; ``read_material``'s ``texture``
callback turns it into a texture id for ``base_color_texture`` (the weight — OpenPBR
``base_weight``, Standard Surface ``base`` — scales the texels). When the callback gives no id
(the file is missing or unreadable; it warns, naming the file) the material keeps its constant
colour: the texture node's authored ``fallback`` / ``default``, else a value authored on the input
next to its connection, else 0.8 grey. A texture on ``opacity`` / ``geometry_opacity``
becomes ``alpha_texture`` (cut-out coverage), one on ``roughness`` / ``specular_roughness``
``roughness_texture`` (both read as raw data, one channel). UsdPreviewSurface with a texture on
``metallic`` (one raw channel) or ``normal`` (a tangent-space normal map: raw RGB, the
texture's scale / bias applied in the program) becomes a node program (``nodes`` /
``inputs``, the engine's Blender-node program) that also carries its other textures.

A MaterialX surface whose inputs are fed by more than a plain texture (math, mix, ramps,
noise, a normal map, …; inside USD or from a referenced ``.mtlx`` file, see
:mod:`penumbra.mtlx`) becomes a node program node by node (:mod:`penumbra.mtlx_program`).

Not supported yet, each named in one warning per material: other textured inputs
(ior, … take the shader's default value), subsurface,
fuzz/sheen, thin film, transmission depth/scatter/dispersion, diffuse
roughness, specular and coat colour.
"""

from __future__ import annotations

import os

import math
from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from .materials_usd_surface import ND_SURFACE

OPENPBR = "ND_open_pbr_surface_surfaceshader"
STANDARD_SURFACE = "ND_standard_surface_surfaceshader"
MTLX_PREVIEW = "ND_UsdPreviewSurface_surfaceshader"
PREVIEW = "UsdPreviewSurface"
MATERIALX_SURFACES = (OPENPBR, STANDARD_SURFACE, MTLX_PREVIEW)

# MaterialX nodes whose value is their input ("value" for constants, "in" for dots and conversions).
_PASS_THROUGH = {"ND_constant_": "value", "ND_dot_": "in", "ND_convert_": "in"}
# Shader ids that mean "a texture lookup".
_TEXTURE_PREFIXES = ("UsdUVTexture", "ND_image_", "ND_tiledimage_", "ND_gltf_image", "ND_hextiledimage")

_EPS = 1e-6


@dataclass
class Surface:
    """A shader's parameters in one Principled-like vocabulary (engine defaults)."""

    base_color: list = field(default_factory=lambda: [0.8, 0.8, 0.8])
    metallic: float = 0.0
    roughness: float = 0.5
    ior: float = 1.5
    specular_ior_level: float = 0.5  # 0 = no specular at all
    transmission: float = 0.0
    transmission_color: list = field(default_factory=lambda: [1.0, 1.0, 1.0])
    coat: float = 0.0
    coat_roughness: float = 0.03
    coat_ior: float = 1.5
    anisotropic: float = 0.0
    thin_walled: bool = False
    emission: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    alpha: float = 1.0
    specular: bool = True  # False: read as plain Lambert (UsdPreviewSurface without specular)
    base_texture_scale: float = 1.0  # multiplies a base colour texture (OpenPBR base_weight, ...)


# Engine wrap modes of UsdUVTexture wrapS/T and MaterialX address modes; None = approximated.
_WRAP = {"repeat": "repeat", "periodic": "repeat", "clamp": "clamp", "mirror": "mirror",
         "useMetadata": "clamp", "black": None, "constant": None}


@dataclass
class TextureRef:
    """A texture driving a shader input: what ``read_material``'s callback needs to load it."""

    input: str  # the shader input it drives, e.g. "diffuseColor"
    node: str  # the texture shader's prim path
    file: Optional[str]  # the file to open (resolved, or anchored to its layer); None: no file
    shown: str  # the file as written in the USD
    colorspace: str = "auto"  # "auto", "sRGB", "raw" or a MaterialX / OCIO name
    wrap: str = "repeat"  # engine wrap mode
    channels: str = "rgb"  # "rgb", or one of "r", "g", "b", "a"
    scale: tuple = (1.0, 1.0, 1.0)
    bias: tuple = (0.0, 0.0, 0.0)
    fallback: Optional[list] = None  # the node's own constant colour, when authored
    varname: str = "st"  # the mesh primvar holding its texture coordinates
    #: a UsdTransform2d on its st: (scale (sx, sy), rotation in degrees, translation (tx, ty))
    transform: Optional[tuple] = None
    notes: list = field(default_factory=list)  # approximations (warned by the material)


def read_material(mat, time, warn: Callable[[str], None],
                  texture: Optional[Callable[[TextureRef, str], Optional[int]]] = None) -> Optional[dict]:
    """The engine dict of UsdShade.Material ``mat`` at ``time``, or None (warned) if nothing is readable.

    ``texture(ref, material_path)`` turns a base colour :class:`TextureRef` into a texture id (or
    None, having warned); without it a textured base colour is a warning and 0.8 grey.
    """
    key = str(mat.GetPath())
    closure = _closure_source(mat)
    if closure is not None:
        return _read_closure(closure, key, time, warn, texture)
    shader, skipped = _pick_shader(mat)
    if skipped and shader is not None:
        warn(f"{key}: surface shader {skipped} is not supported; using its {shader.GetIdAttr().Get()}")
    if shader is None:
        if skipped:
            warn(f"{key}: surface shader {skipped} is not supported; using the default grey material")
            return None
        warn(f"{key}: no UsdPreviewSurface or MaterialX (OpenPBR / Standard Surface) surface shader; "
             "using the default grey material")
        return None
    return _read_surface(shader, key, time, warn, texture)


#: MaterialX shader mixes (penumbra.closures): mix·fg + (1 − mix)·bg, in1 + in2
MIX_SURFACE, ADD_SURFACE = "ND_mix_surfaceshader", "ND_add_surfaceshader"


def _closure_source(mat):
    """The MaterialX mix / add of surface shaders on ``mat``'s surface output, or None."""
    for context in ("mtlx", ""):
        out = mat.GetSurfaceOutput(context)
        if out and out.HasConnectedSource():
            shader, _, _ = mat.ComputeSurfaceSource(context)
            if shader and shader.GetIdAttr().Get() in (MIX_SURFACE, ADD_SURFACE):
                return shader
    return None


def _read_closure(shader, key, time, warn, texture, depth: int = 0) -> dict:
    """A mix / add of surface shaders (nested ones too) as the engine's mix dict, each side
    read as a surface of its own; the mix factor is a constant (a connected one is warned)."""
    from pxr import UsdShade

    from . import closures

    sid = shader.GetIdAttr().Get()
    notes: list = []

    def side(name):
        inp = shader.GetInput(name)
        src = inp.GetConnectedSource() if inp and inp.HasConnectedSource() else None
        if not src or depth > 16:
            return dict(closures.NOTHING)
        sh = UsdShade.Shader(src[0].GetPrim())
        if sh and sh.GetIdAttr().Get() in (MIX_SURFACE, ADD_SURFACE):
            return _read_closure(sh, key, time, warn, texture, depth + 1)
        if sh and sh.GetIdAttr().Get() in MATERIALX_SURFACES:
            return _read_surface(sh, key, time, warn, texture)
        notes.append(f"{name} is {sh.GetIdAttr().Get() if sh else '?'} (nothing used)")
        return dict(closures.NOTHING)

    if sid == ADD_SURFACE:
        d = closures.add(side("in1"), side("in2"), note=notes.append)
    else:
        inp = shader.GetInput("mix")
        fac, nodes, link = 0.0, None, None
        if inp and inp.Get(time) is not None:
            fac = float(inp.Get(time))
        if inp and inp.HasConnectedSource():
            nodes, link, fac = _mix_factor(shader, inp, time, texture, key, fac, notes)
        # mix·fg + (1 − mix)·bg = (1 − fac)·bg + fac·fg
        d = closures.mix(side("bg"), side("fg"), fac, nodes, link, note=notes.append)
    if notes:
        warn(f"{key}: not supported yet, ignored: {'; '.join(notes)}")
    return d


def _mix_factor(shader, inp, time, texture, key, fac, notes):
    """(nodes, link, constant) of a connected ``ND_mix_surfaceshader`` factor: its network as
    a node program (the one MaterialX network reader, ``mtlx_program``); a network of
    constants gives its value, an unreadable one the input's own value (noted)."""
    from .mtlx_program import _Builder

    b = _Builder(_Inputs(shader, time), texture, key)
    v = b.value(inp, "roughness")
    b.notes_to(notes)
    if isinstance(v, list) and len(v) == 2 and isinstance(v[1], str):
        return b.nodes, v, fac
    if v is not None and not isinstance(v, list):
        return None, None, float(v)
    notes.append("a connected mix factor (its default value is used)")
    return None, None, fac


def _read_surface(shader, key, time, warn, texture) -> dict:
    """The engine dict of one surface shader of material ``key``."""
    sid = shader.GetIdAttr().Get()
    inputs = _Inputs(shader, time)
    base = {OPENPBR: "base_color", STANDARD_SURFACE: "base_color"}.get(sid, "diffuseColor")
    if sid == ND_SURFACE:
        from .materials_usd_surface import read as read_nd_surface

        surface, inputs, base = read_nd_surface(shader, time, _Inputs, Surface, _blender_written(shader))
    elif sid == OPENPBR:
        surface = _openpbr(inputs)
    elif sid == STANDARD_SURFACE:
        surface = _standard_surface(inputs)
    else:
        surface = _preview(inputs)
    programmed = sid == PREVIEW and texture is not None and any(
        n in inputs.sources for n in ("metallic", "normal", "emissiveColor"))
    if programmed and "metallic" in inputs.sources:
        surface.specular = True  # a textured metallic needs the Principled lobe set
    d = to_engine_dict(surface, key, inputs.notes)
    if texture is not None and base in inputs.sources and d["type"] in ("diffuse", "conductor", "principled"):
        ref = inputs.texture_ref(base)
        if ref is not None:
            k = surface.base_texture_scale
            ref.scale = tuple(float(x) * k for x in ref.scale)
            ref.bias = tuple(float(x) * k for x in ref.bias)
            inputs.textured = [n for n in inputs.textured if n != base]
            inputs.notes.extend(ref.notes)
            tid = texture(ref, key)
            own = inputs.own_value(base)
            if tid is not None:
                d["base_color_texture"] = tid
            elif ref.fallback is not None:
                d["base_color"] = _color([float(c) * k for c in ref.fallback[:3]], "fallback", inputs.notes)
            elif own is not None:
                d["base_color"] = _color([float(c) * k for c in own[:3]], base, inputs.notes)
    rough = {OPENPBR: "specular_roughness", STANDARD_SURFACE: "specular_roughness"}.get(sid, "roughness")
    if d["type"] in ("conductor", "dielectric", "principled"):
        tid = _data_texture(inputs, rough, texture, key)
        if tid is not None:
            d["roughness_texture"] = tid
    opacity = {OPENPBR: "geometry_opacity", STANDARD_SURFACE: "opacity"}.get(sid, "opacity")
    if sid == PREVIEW and opacity in inputs.sources and inputs.float("opacityThreshold", 0.0) > 0.0:
        inputs.notes.append("opacityThreshold on a textured opacity (the coverage is used as is)")
    tid = _data_texture(inputs, opacity, texture, key)
    if tid is not None:
        d.pop("alpha", None)
        d["alpha_texture"] = tid
    if programmed or (sid == PREVIEW and inputs.transforms):
        _preview_program(d, inputs, texture, key)
    if sid == PREVIEW and "nodes" not in d and d["type"] in ("diffuse", "conductor", "principled"):
        _primvar_color(d, shader, inputs)
    if sid in MATERIALX_SURFACES and texture is not None:
        from .mtlx_program import mtlx_program, needs_program

        try:
            if needs_program(shader, sid):
                mtlx_program(d, shader, sid, inputs, texture, key)
        except (TypeError, ValueError, IndexError, KeyError) as e:  # malformed values in the network
            inputs.notes.append(f"its MaterialX network ({type(e).__name__}: {e}; the constant values are used)")
    if sid == ND_SURFACE and texture is not None:
        from .mtlx_program import edf_program

        try:
            edf_program(d, shader, inputs, texture, key)
        except (TypeError, ValueError, IndexError, KeyError) as e:  # malformed values in the network
            inputs.notes.append(f"its emission network ({type(e).__name__}: {e}; the constant value is used)")
    if inputs.textured:
        names = ", ".join(inputs.textured)
        inputs.notes.append(f"textures (inputs {names} use the shader's default value)")
    if inputs.notes:
        warn(f"{key}: not supported yet, ignored: {'; '.join(inputs.notes)}")
    return d


def _preview_program(d: dict, inputs, texture, key: str):
    """UsdPreviewSurface with a textured metallic or normal: every texture becomes an image
    node of one node program (the engine's, as for Blender's node graphs): base colour,
    roughness and opacity textures move into it, metallic reads one raw channel, and the
    normal map's texture (raw, scale / bias applied in the program, so values in [-1, 1]
    survive) feeds a tangent-space Normal Map node."""
    metal = normal = emissive = None
    if "metallic" in inputs.sources and d["type"] == "principled":
        metal = _data_texture(inputs, "metallic", texture, key)
    if "emissiveColor" in inputs.sources:
        emissive = _emission_texture(inputs, texture, key)
    if "normal" in inputs.sources:
        ref = inputs.texture_ref("normal")
        # a missing file stays the "normal map" note (its loader warning would repeat the
        # base colour's when both read one file)
        if ref is not None and ref.file is not None and os.path.exists(ref.file):
            scale, bias = ref.scale, ref.bias
            ref.scale, ref.bias = (1.0, 1.0, 1.0), (0.0, 0.0, 0.0)
            if ref.colorspace == "auto":
                ref.colorspace = "raw"
            ref.channels = "rgb"
            inputs.notes.extend(ref.notes)
            tid = texture(ref, key)
            if tid is not None:
                normal = (tid, scale, bias)
                inputs.textured = [n for n in inputs.textured if n != "normal"]
                inputs.notes[:] = [n for n in inputs.notes if n != "normal map"]
    if metal is None and normal is None and emissive is None and not inputs.transforms:
        return
    nodes, slots = [], {}
    source = {"base_color": "diffuseColor", "roughness": "roughness", "alpha": "opacity",
              "metallic": "metallic", "normal": "normal", "emission": "emissiveColor"}

    def image(tid, slot):
        node = {"type": "tex_image", "texture": tid}
        t = inputs.transforms.get(source[slot])
        if t is not None:
            nodes.append({"type": "tex_coord"})
            m = _st_mapping(t)
            m["inputs"]["vector"] = [len(nodes) - 1, "uv"]
            nodes.append(m)
            node["inputs"] = {"vector": [len(nodes) - 1, "vector"]}
        nodes.append(node)
        slots[slot] = [len(nodes) - 1, "color"]

    for tkey, slot in (("base_color_texture", "base_color"), ("roughness_texture", "roughness"),
                       ("alpha_texture", "alpha")):
        if d.get(tkey) is not None:
            image(d.pop(tkey), slot)
    if metal is not None:
        image(metal, "metallic")
    if emissive is not None:
        image(emissive, "emission")  # emissiveColor is radiance: the texel is the emission
    if normal is not None:
        tid, scale, bias = normal
        image(tid, "normal")
        # the normal map node reads a colour c as 2c − 1: c = (tex·scale + bias + 1) / 2
        nodes.append({"type": "vector_math", "operation": "multiply_add", "inputs": {
            "vector": [len(nodes) - 1, "color"],
            "vector_001": [0.5 * float(x) for x in scale],
            "vector_002": [0.5 * (float(x) + 1.0) for x in bias]}})
        nodes.append({"type": "normal_map", "inputs": {"color": [len(nodes) - 1, "vector"]}})
        slots["normal"] = [len(nodes) - 1, "normal"]
    d["nodes"], d["inputs"] = nodes, slots


def _emission_texture(inputs, texture, key: str) -> Optional[int]:
    """The texture id of a textured emissiveColor (its colour, scale / bias applied), or None."""
    ref = inputs.texture_ref("emissiveColor")
    if ref is None:
        return None
    inputs.notes.extend(ref.notes)
    tid = texture(ref, key)
    if tid is not None:
        inputs.textured = [n for n in inputs.textured if n != "emissiveColor"]
    return tid


def _transform2d(reader, time) -> tuple:
    """(scale, rotation°, translation) of a UsdTransform2d (its fallbacks where unauthored)."""
    def get(name, default):
        v = _input_value(reader, name, time)
        return default if v is None else v
    sc = [float(x) for x in get("scale", (1.0, 1.0))][:2]
    tr = [float(x) for x in get("translation", (0.0, 0.0))][:2]
    return (tuple(sc), float(get("rotation", 0.0)), tuple(tr))


def _st_mapping(transform) -> dict:
    """UsdTransform2d as the engine's Mapping node (point): st' = T + R(θ) · (S · st) — the
    UsdPreviewSurface spec's order (scale, then rotate counter-clockwise, then translate)."""
    (sx, sy), deg, (tx, ty) = transform
    return {"type": "mapping", "vector_type": "point", "inputs": {
        "location": [tx, ty, 0.0], "rotation": [0.0, 0.0, math.radians(deg)], "scale": [sx, sy, 1.0]}}


def _primvar_color(d: dict, shader, inputs):
    """diffuseColor from a UsdPrimvarReader_float3 (displayColor, or another colour primvar):
    a node program reading the mesh's colour attribute."""
    reader = _upstream_shader(shader.GetInput("diffuseColor"))
    if reader is None or not str(reader.GetIdAttr().Get() or "").startswith("UsdPrimvarReader_float3"):
        return
    name = str(_input_value(reader, "varname", inputs.time) or "displayColor")
    d["nodes"] = [{"type": "color_attribute", "attribute_name": name}]
    d["inputs"] = {"base_color": [0, "color"]}
    inputs.notes[:] = [n for n in inputs.notes if not n.startswith("diffuseColor is connected to")]


def _data_texture(inputs, name: str, texture, key: str) -> Optional[int]:
    """The texture id for a textured scalar input (roughness, opacity): one channel, raw data
    (never colour-converted); None when it is not textured or cannot be loaded (warned)."""
    if texture is None or name not in inputs.sources:
        return None
    ref = inputs.texture_ref(name)
    if ref is None:
        return None
    if ref.colorspace == "auto":
        ref.colorspace = "raw"
    if ref.channels == "rgb":
        ref.channels = "r"
    inputs.textured = [n for n in inputs.textured if n != name]
    inputs.notes.extend(ref.notes)
    return texture(ref, key)


def _blender_written(shader) -> bool:
    """Blender's exporter marks each Material it writes (``userProperties:blender:data_name``)."""
    prim = shader.GetPrim()
    while prim and not prim.IsPseudoRoot():
        if prim.HasAttribute("userProperties:blender:data_name"):
            return True
        prim = prim.GetParent()
    return False


def _pick_shader(mat):
    """``(shader, skipped)``: the MaterialX surface shader if it is one we read, else the
    UsdPreviewSurface, else None; ``skipped`` names an unreadable MaterialX / other shader seen."""
    found = []
    for context in ("mtlx", ""):
        out = mat.GetSurfaceOutput(context)
        if not out or not out.HasConnectedSource():
            continue
        shader, _, _ = mat.ComputeSurfaceSource(context)
        if shader:
            found.append(shader)
    from .materials_usd_surface import unreadable

    ids = [str(sh.GetIdAttr().Get() or sh.GetPath()) for sh in found]
    why = {k: unreadable(sh) for k, (sh, i) in enumerate(zip(found, ids)) if i == ND_SURFACE}
    readable = [i in MATERIALX_SURFACES or (i == ND_SURFACE and why[k] is None) for k, i in enumerate(ids)]
    pick = next((sh for sh, ok in zip(found, readable) if ok), None)
    if pick is None:
        pick = next((sh for sh, i in zip(found, ids) if i == PREVIEW), None)
    # Only a shader of the mtlx context (the first found) that we skip is worth a word.
    skipped = None
    if found and not readable[0] and ids[0] != PREVIEW:
        skipped = f"{ids[0]} ({why[0]})" if ids[0] == ND_SURFACE else ids[0]
    return pick, skipped


class _Inputs:
    """Constant values of a shader's inputs; connections are followed through
    NodeGraphs and constant/dot nodes, textures are recorded in ``textured``."""

    def __init__(self, shader, time):
        self.shader, self.time = shader, time
        self.textured: list[str] = []
        self.sources: dict = {}  # textured input -> (texture shader, its output attribute)
        self.notes: list[str] = []  # unsupported features found
        self.transforms: dict = {}  # textured input -> its TextureRef.transform

    def raw(self, name):
        """The value, or None when unauthored / not a constant."""
        inp = self.shader.GetInput(name)
        if not inp:
            return None
        return self._value(inp, name, depth=0)

    def _value(self, inp, name, depth):
        from pxr import UsdShade

        if not inp.HasConnectedSource():
            return inp.Get(self.time)
        if depth > 16:
            return None
        for attr in inp.GetValueProducingAttributes():
            _, kind = UsdShade.Utils.GetBaseNameAndType(attr.GetName())
            if kind != UsdShade.AttributeType.Output:
                return attr.Get(self.time)  # a NodeGraph / Material interface input
            src = UsdShade.Shader(attr.GetPrim())
            sid = str(src.GetIdAttr().Get() or "") if src else ""
            for prefix, port in _PASS_THROUGH.items():
                if sid.startswith(prefix):
                    nxt = src.GetInput(port)
                    return self._value(nxt, name, depth + 1) if nxt else None
            if sid.startswith(_TEXTURE_PREFIXES):
                self.textured.append(name)
                self.sources.setdefault(name, (src, attr))
            else:
                self.notes.append(f"{name} is connected to {sid or attr.GetPrim().GetPath()}")
            return None
        return None

    def float(self, name, default: float) -> float:
        v = self.raw(name)
        if v is None:
            return default
        try:
            v = float(v)
        except (TypeError, ValueError):
            return default
        return v if math.isfinite(v) else default

    def color(self, name, default, textured=None) -> list:
        """A colour; ``textured`` (if given) replaces the default when a texture drives the input."""
        n = len(self.textured)
        v = self.raw(name)
        if v is None:
            return list(textured if textured is not None and len(self.textured) > n else default)
        try:
            c = [float(x) for x in v][:3]
        except TypeError:  # a float where a colour was expected
            c = [float(v)] * 3
        if len(c) != 3 or not all(math.isfinite(x) for x in c):
            return list(default)
        return c

    def flag(self, name, default: bool) -> bool:
        v = self.raw(name)
        return default if v is None else bool(v)

    def connected(self, name) -> bool:
        inp = self.shader.GetInput(name)
        return bool(inp) and inp.HasConnectedSource()

    def own_value(self, name) -> Optional[list]:
        """The value authored on input ``name`` next to its connection (a textured input's constant)."""
        inp = self.shader.GetInput(name)
        if not inp or not inp.GetAttr().HasAuthoredValue():
            return None
        v = inp.GetAttr().Get(self.time)
        try:
            c = [float(x) for x in v]
        except TypeError:
            return None
        return c if len(c) >= 3 and all(math.isfinite(x) for x in c) else None

    def texture_ref(self, name) -> Optional[TextureRef]:
        """The :class:`TextureRef` of the texture node driving input ``name`` (None if none)."""
        if name not in self.sources:
            return None
        src, out = self.sources[name]
        return self.ref_for(name, src, out)

    def ref_for(self, name, src, out) -> TextureRef:
        """The :class:`TextureRef` of texture shader ``src`` (output attribute ``out``) feeding ``name``."""
        sid = str(src.GetIdAttr().Get() or "")
        ref = TextureRef(input=name, node=str(src.GetPath()), file=None, shown="")
        file_attr = _value_attr(src.GetInput("file"))
        if file_attr is not None:
            asset = file_attr.Get(self.time)
            if asset is not None and str(asset.path):
                from .usd_lights import resolve_asset

                ref.file, ref.shown = resolve_asset(file_attr, asset)
        if sid.startswith("UsdUVTexture"):
            self._uv_texture(src, out, ref)
        else:
            self._mtlx_image(src, sid, file_attr, ref)
        return ref

    def _uv_texture(self, src, out, ref: TextureRef):
        """UsdUVTexture: output channel, wrapS/T, sourceColorSpace, scale/bias, fallback, st reader."""
        port = out.GetName().split(":")[-1]
        ref.channels = port if port in ("r", "g", "b", "a") else "rgb"
        ref.colorspace = str(_input_value(src, "sourceColorSpace", self.time) or "auto")
        ref.wrap = _wrap_mode(_input_value(src, "wrapS", self.time) or "useMetadata",
                              _input_value(src, "wrapT", self.time) or "useMetadata", ref.notes, ref.node)
        scale = _input_value(src, "scale", self.time)
        bias = _input_value(src, "bias", self.time)
        pick = {"r": 0, "g": 1, "b": 2, "a": 3}.get(ref.channels)
        if scale is not None:
            sc = [float(x) for x in scale]
            ref.scale = tuple(sc[:3]) if pick is None else (sc[pick],) * 3
        if bias is not None:
            bi = [float(x) for x in bias]
            ref.bias = tuple(bi[:3]) if pick is None else (bi[pick],) * 3
        fb = _input_value(src, "fallback", self.time) if src.GetInput("fallback") else None
        if fb is not None and src.GetInput("fallback").GetAttr().HasAuthoredValue():
            fb = [float(x) for x in fb]
            ref.fallback = fb[:3] if pick is None else [fb[pick]] * 3
        st = src.GetInput("st")
        reader = _upstream_shader(st)
        hops = 0
        while reader is not None and hops < 8:
            rid = str(reader.GetIdAttr().Get() or "")
            if rid.startswith("UsdPrimvarReader"):
                v = _input_value(reader, "varname", self.time)
                ref.varname = str(v) if v else "st"
                break
            if rid == "UsdTransform2d":
                moved = any(_differs(_input_value(reader, n, self.time), d) for n, d in
                            (("scale", (1.0, 1.0)), ("translation", (0.0, 0.0)), ("rotation", 0.0)))
                if moved and ref.transform is not None:
                    ref.notes.append(f"{reader.GetPath()}: a second UsdTransform2d of the texture coordinates")
                elif moved:
                    ref.transform = _transform2d(reader, self.time)
                    self.transforms[ref.input] = ref.transform
                reader = _upstream_shader(reader.GetInput("in"))
                hops += 1
                continue
            ref.notes.append(f"{ref.node}: st from {rid or reader.GetPath()} (read as the mesh's st)")
            break

    def _mtlx_image(self, src, sid, file_attr, ref: TextureRef):
        """MaterialX image / tiledimage: address modes, file colorSpace, default, texcoord."""
        ref.channels = "r" if sid.endswith("_float") else "rgb"
        if file_attr is not None and file_attr.HasColorSpace():
            ref.colorspace = str(file_attr.GetColorSpace())
        ref.wrap = _wrap_mode(_input_value(src, "uaddressmode", self.time) or "periodic",
                              _input_value(src, "vaddressmode", self.time) or "periodic", ref.notes, ref.node)
        dflt = src.GetInput("default")
        if dflt and dflt.GetAttr().HasAuthoredValue():
            v = dflt.Get(self.time)
            try:
                fb = [float(x) for x in v]
            except TypeError:
                fb = [float(v)] * 3
            ref.fallback = (fb * 3)[:3] if len(fb) == 1 else fb[:3]
        if sid.startswith("ND_tiledimage"):
            for n, d in (("uvtiling", (1.0, 1.0)), ("uvoffset", (0.0, 0.0))):
                if _differs(_input_value(src, n, self.time), d):
                    ref.notes.append(f"{ref.node}: {n}")
        tc = _upstream_shader(src.GetInput("texcoord"))
        if tc is not None:
            tid = str(tc.GetIdAttr().Get() or "")
            if tid.startswith("ND_texcoord"):
                index = _input_value(tc, "index", self.time)
                if index not in (None, 0):
                    ref.notes.append(f"{ref.node}: UV set {index} (the mesh's st is used)")
            elif tid.startswith("ND_geompropvalue"):
                v = _input_value(tc, "geomprop", self.time)
                ref.varname = str(v) if v else "st"
            else:
                ref.notes.append(f"{ref.node}: texcoord from {tid or tc.GetPath()} (read as the mesh's st)")


def _value_attr(inp):
    """The attribute that holds ``inp``'s value (through connections to interface inputs)."""
    if not inp:
        return None
    if not inp.HasConnectedSource():
        return inp.GetAttr()
    for attr in inp.GetValueProducingAttributes():
        return attr
    return None


def _input_value(shader, name, time):
    attr = _value_attr(shader.GetInput(name))
    return None if attr is None else attr.Get(time)


def _upstream_shader(inp):
    """The shader whose output feeds ``inp`` (through NodeGraphs), or None."""
    from pxr import UsdShade

    if not inp or not inp.HasConnectedSource():
        return None
    for attr in inp.GetValueProducingAttributes():
        _, kind = UsdShade.Utils.GetBaseNameAndType(attr.GetName())
        if kind == UsdShade.AttributeType.Output:
            sh = UsdShade.Shader(attr.GetPrim())
            return sh if sh else None
    return None


def _differs(v, default) -> bool:
    if v is None:
        return False
    try:
        a = np.asarray([float(x) for x in v]) if not np.isscalar(v) else np.asarray([float(v)])
    except TypeError:
        a = np.asarray([float(v)])
    return bool(np.any(np.abs(a - np.asarray(default, dtype=float).reshape(-1)) > 1e-6))


def _wrap_mode(s, t, notes: list, node: str) -> str:
    """The engine wrap of a (S, T) pair: S wins when they differ; black / constant borders clamp."""
    s, t = str(s), str(t)
    if s != t:
        notes.append(f"{node}: wrap modes {s} / {t} differ (using {s} for both)")
    mode = _WRAP.get(s, "")
    if mode is None:
        notes.append(f"{node}: wrap {s} (a black border; clamped instead)")
        return "clamp"
    if mode == "":
        notes.append(f"{node}: unknown wrap {s!r} (repeat used)")
        return "repeat"
    return mode


def _openpbr(i: _Inputs) -> Surface:
    """OpenPBR Surface (defaults from the OpenPBR 1.1 specification)."""
    s = Surface()
    s.base_texture_scale = i.float("base_weight", 1.0)
    s.base_color = _scale(i.color("base_color", (0.8, 0.8, 0.8)), s.base_texture_scale)
    s.metallic = i.float("base_metalness", 0.0)
    s.roughness = i.float("specular_roughness", 0.3)
    s.ior = i.float("specular_ior", 1.5)
    s.specular_ior_level = i.float("specular_weight", 1.0) / 2.0
    s.anisotropic = i.float("specular_roughness_anisotropy", 0.0)
    s.transmission = i.float("transmission_weight", 0.0)
    if s.transmission > 0.0:  # Blender connects a base colour texture here too; it only matters then
        s.transmission_color = i.color("transmission_color", (1.0, 1.0, 1.0))
    s.coat = i.float("coat_weight", 0.0)
    s.coat_roughness = i.float("coat_roughness", 0.0)
    s.coat_ior = i.float("coat_ior", 1.6)
    s.emission = _scale(i.color("emission_color", (1.0, 1.0, 1.0)), i.float("emission_luminance", 0.0))
    s.alpha = i.float("geometry_opacity", 1.0)
    s.thin_walled = i.flag("geometry_thin_walled", False)
    _unsupported(i, s, weights=("subsurface_weight", "fuzz_weight", "thin_film_weight"),
                 nonzero=("base_diffuse_roughness", "transmission_depth", "transmission_dispersion_scale"),
                 colors=("specular_color", "coat_color"), normal="geometry_normal")
    return s


def _standard_surface(i: _Inputs) -> Surface:
    """Autodesk Standard Surface (defaults from its specification)."""
    s = Surface()
    s.base_texture_scale = i.float("base", 0.8)
    s.base_color = _scale(i.color("base_color", (1.0, 1.0, 1.0)), s.base_texture_scale)
    s.metallic = i.float("metalness", 0.0)
    s.roughness = i.float("specular_roughness", 0.2)
    s.ior = i.float("specular_IOR", 1.5)
    s.specular_ior_level = i.float("specular", 1.0) / 2.0
    s.anisotropic = i.float("specular_anisotropy", 0.0)
    s.transmission = i.float("transmission", 0.0)
    if s.transmission > 0.0:
        s.transmission_color = i.color("transmission_color", (1.0, 1.0, 1.0))
    s.coat = i.float("coat", 0.0)
    s.coat_roughness = i.float("coat_roughness", 0.1)
    s.coat_ior = i.float("coat_IOR", 1.5)
    s.emission = _scale(i.color("emission_color", (1.0, 1.0, 1.0)), i.float("emission", 0.0))
    s.alpha = float(np.mean(i.color("opacity", (1.0, 1.0, 1.0))))
    s.thin_walled = i.flag("thin_walled", False)
    _unsupported(i, s, weights=("subsurface", "sheen", "thin_film_thickness"),
                 nonzero=("diffuse_roughness", "transmission_depth", "transmission_dispersion"),
                 colors=("specular_color", "coat_color"), normal="normal")
    return s


def _preview(i: _Inputs) -> Surface:
    """UsdPreviewSurface (also its MaterialX node ND_UsdPreviewSurface_surfaceshader)."""
    s = Surface()
    s.base_color = i.color("diffuseColor", (0.18, 0.18, 0.18), textured=(0.8, 0.8, 0.8))
    s.emission = i.color("emissiveColor", (0.0, 0.0, 0.0))
    opacity = i.float("opacity", 1.0)
    threshold = i.float("opacityThreshold", 0.0)
    s.alpha = (0.0 if opacity < threshold else 1.0) if threshold > 0.0 else opacity
    metallic = i.float("metallic", 0.0)
    roughness = i.float("roughness", 0.5)
    ior = i.float("ior", 1.5)
    clearcoat = i.float("clearcoat", 0.0)
    s.coat, s.coat_roughness = clearcoat, i.float("clearcoatRoughness", 0.01)
    s.roughness, s.ior = roughness, ior
    if i.float("useSpecularWorkflow", 0) >= 0.5:
        spec = i.color("specularColor", (0.0, 0.0, 0.0))
        s.metallic = 0.0
        if max(spec) <= 0.0 and clearcoat <= 0.0:
            s.specular = False
        else:
            f0 = ((ior - 1.0) / (ior + 1.0)) ** 2 if ior > 0 else 0.04
            level = float(np.mean(spec)) / (2.0 * max(f0, 1e-4))
            if level > 1.0:
                i.notes.append(f"specularColor {_fmt(spec)} is brighter than a dielectric of ior {ior:g} allows")
            s.specular_ior_level = level
            if np.ptp(spec) > _EPS:
                i.notes.append("coloured specularColor (its mean is used)")
    else:
        s.metallic = metallic
        # Blender's own (non-standard) input: its Specular IOR Level.
        s.specular_ior_level = i.float("specular", 0.5)
        authored = any(_authored_differs(i, n, d) for n, d in (("roughness", 0.5), ("ior", 1.5)))
        s.specular = metallic > 0.0 or clearcoat > 0.0 or authored
    for name in ("normal", "displacement", "occlusion"):
        if i.connected(name):
            if name == "normal":
                i.raw(name)  # records its texture (a node program reads it)
            i.notes.append(f"{name} map")
    return s


def _authored_differs(i: _Inputs, name: str, default: float) -> bool:
    v = i.raw(name)
    return v is not None and abs(float(v) - default) > _EPS


def _unsupported(i: _Inputs, s: Surface, weights, nonzero, colors, normal):
    for name in weights:
        v = i.float(name, 0.0)
        if v > 0.0:
            i.notes.append(f"{name} {v:g}")
    for name in nonzero:
        v = i.float(name, 0.0)
        if v != 0.0:
            i.notes.append(f"{name} {v:g}")
    for name in colors:
        c = i.color(name, (1.0, 1.0, 1.0))
        if any(abs(x - 1.0) > _EPS for x in c):
            i.notes.append(f"{name} {_fmt(c)}")
    if i.connected(normal):
        i.notes.append(f"{normal} (normal map)")


def to_engine_dict(s: Surface, key: str, notes: list) -> dict:
    """The simplest engine material dict for ``s``; out-of-range values are clamped (noted)."""
    unit = lambda name, v: _clamp(v, 0.0, 1.0, name, notes)  # noqa: E731
    metallic, transmission, coat = unit("metallic", s.metallic), unit("transmission", s.transmission), unit(
        "coat", s.coat)
    roughness, anisotropic = unit("roughness", s.roughness), unit("anisotropic", s.anisotropic)
    base = _color(s.base_color, "base_color", notes)
    ior = s.ior
    if not ior > 0.0:
        notes.append(f"ior {ior:g} (using 1.5)")
        ior = 1.5
    if s.thin_walled and not (transmission >= 1.0 - _EPS and metallic <= 0.0 and coat <= 0.0):
        notes.append("thin_walled (only for pure transmission)")
    if not s.specular:
        d = {"type": "diffuse", "base_color": base}
    elif metallic >= 1.0 - _EPS and coat <= 0.0:
        d = {"type": "conductor", "base_color": base, "roughness": roughness}
        if anisotropic > 0.0:
            d["anisotropic"] = anisotropic
    elif transmission >= 1.0 - _EPS and metallic <= 0.0 and coat <= 0.0:
        tint = _color(s.transmission_color, "transmission_color", notes)
        if not s.thin_walled:
            tint = [_round(math.sqrt(c)) for c in tint]
        d = {"type": "dielectric", "ior": _round(ior), "roughness": roughness, "thin_walled": bool(s.thin_walled),
             "transmission_color": tint}
        if anisotropic > 0.0:
            d["anisotropic"] = anisotropic
    elif metallic <= 0.0 and transmission <= 0.0 and coat <= 0.0 and s.specular_ior_level <= 0.0:
        d = {"type": "diffuse", "base_color": base}
    else:
        d = {
            "type": "principled",
            "base_color": base,
            "metallic": metallic,
            "roughness": roughness,
            "ior": _round(ior),
            "specular_ior_level": unit("specular_ior_level", s.specular_ior_level),
            "transmission": transmission,
            "coat": coat,
            "coat_roughness": unit("coat_roughness", s.coat_roughness),
            "anisotropic": anisotropic,
        }
        if coat > 0.0 and abs(s.coat_ior - 1.5) > _EPS and s.coat_ior > 0.0:
            d["coat_ior"] = _round(s.coat_ior)
        if transmission > 0.0 and any(abs(a - b) > 1e-3 for a, b in zip(s.transmission_color, s.base_color)):
            notes.append("transmission_color differs from base_color (the principled lobe tints by base_color)")
    emission = [max(0.0, _round(c)) for c in s.emission]
    if any(c > 0.0 for c in emission):
        d["emission"] = emission
    alpha = unit("alpha", s.alpha)
    if alpha < 1.0:
        d["alpha"] = alpha
    return d


def _clamp(v: float, lo: float, hi: float, name: str, notes: list) -> float:
    v = _round(v)
    if v < lo - _EPS or v > hi + _EPS:
        notes.append(f"{name} {v:g} outside [{lo:g}, {hi:g}] (clamped)")
    return min(max(v, lo), hi)


def _color(c, name: str, notes: list) -> list:
    c = [_round(x) for x in c]
    if max(c) > 1.0 + _EPS or min(c) < -_EPS:
        notes.append(f"{name} {_fmt(c)} outside [0, 1] (clamped)")
    return [min(max(x, 0.0), 1.0) for x in c]


def _scale(c, k: float) -> list:
    return [float(np.float32(x) * np.float32(k)) for x in c]


def _round(x: float) -> float:
    """A float32-valued USD number as the Python float it was written as (0.725, not 0.72500002)."""
    return float(str(np.float32(x)))


def _fmt(c) -> str:
    return "(" + ", ".join(f"{x:g}" for x in c) + ")"
