"""Blender shader node trees -> engine material dicts (README, "Scene dictionaries").

BSDF inputs fed by texture / math / colour nodes become a node program evaluated per hit
(``penumbra.node_program``, shared with other front ends); a plain Image Texture keeps the
texture keys.

Principled BSDF, Diffuse, Glossy/Anisotropic, Metallic, Glass, Emission (Color / Strength
driven by nodes: the program's ``emission`` input, per point), Transparent,
Mix Shader and Add Shader (``penumbra.closures``: real mixes, the factor constant or a node
program per hit). The Principled parameters go
through ``penumbra.materials_usd.to_engine_dict`` — the very rule the USD
loader applies to Blender's MaterialX export — so both transfers agree.
Anything else: grey diffuse and one warning per material.
"""

from __future__ import annotations

import math

import bpy
import numpy as np

from .deps import penumbra  # noqa: F401
from penumbra.materials_usd import Surface, to_engine_dict
from penumbra import closures
from penumbra.node_program import ProgramBuilder, emission_input, program_input
from penumbra.textures import srgb_to_linear

FALLBACK = {"type": "diffuse", "base_color": [0.8, 0.8, 0.8]}


def image_pixels(image, keep_alpha: bool = False) -> np.ndarray:
    """An image's pixels as linear float32 [H, W, C] (C = 3, or 4 with alpha), row 0 on top."""
    w, h = image.size
    c = image.channels
    if w == 0 or h == 0:
        raise ValueError(f"image '{image.name}' has no pixels (missing file?)")
    buf = np.empty(w * h * c, dtype=np.float32)
    image.pixels.foreach_get(buf)
    px = buf.reshape(h, w, c)[::-1]
    if c >= 3:
        rgb = px[..., :3]
    else:
        rgb = np.repeat(px[..., :1], 3, axis=2)
    space = image.colorspace_settings.name
    # float images: Blender's pixels are already scene-linear; byte images: values as stored.
    if not image.is_float and space.lower().startswith("srgb"):
        rgb = srgb_to_linear(rgb)
    if keep_alpha and c == 4:
        rgb = np.concatenate([rgb, px[..., 3:4]], axis=2)
    return np.ascontiguousarray(rgb, dtype=np.float32)


class MaterialConverter:
    """Converts materials once each; textures are added to ``scene`` once each."""

    def __init__(self, scene, warn):
        self.scene = scene
        self.warn = warn
        self.textures: dict = {}

    def texture_id(self, image, what, channel="color", extension="REPEAT"):
        """Texture id of ``image`` (added once per use): its colour, or for ``channel`` "alpha" /
        "grey" a one-channel coverage texture from its alpha channel / the mean of its colour;
        the Image Texture node's extension becomes the wrap mode."""
        wrap = _WRAP.get(extension, "repeat")
        key = (image.name if channel == "color" else f"{image.name}:{channel}") + ("" if wrap == "repeat" else f":{wrap}")
        if key not in self.textures:
            try:
                px = image_pixels(image, keep_alpha=channel in ("alpha", "rgba"))
                if channel == "alpha":
                    px = px[..., 3:4] if px.shape[2] == 4 else np.ones_like(px[..., :1])
                elif channel == "grey":
                    px = px.mean(axis=2, keepdims=True)
                self.textures[key] = self.scene.add_texture(key, np.ascontiguousarray(px), wrap=wrap)
            except Exception as e:  # a missing file, etc.
                self.warn(f"{what}: image '{image.name}' not used ({e})")
                self.textures[key] = None
        return self.textures[key]

    def convert(self, mat) -> dict:
        if mat is None:
            return dict(FALLBACK)
        notes: list = []
        try:
            d = self._convert(mat, notes)
        except Exception as e:  # never let one material stop the render
            notes.append(f"could not be read ({e})")
            d = dict(FALLBACK)
        if notes:
            self.warn(f"material '{mat.name}': " + "; ".join(notes))
        return d

    # --- node tree -------------------------------------------------------------------------
    def _convert(self, mat, notes) -> dict:
        tree = mat.node_tree if (bpy.app.version >= (5, 0, 0) or mat.use_nodes) else None
        if tree is None:
            c = list(mat.diffuse_color)[:3]
            return {"type": "diffuse", "base_color": [min(max(x, 0.0), 1.0) for x in c]}
        out = None
        for n in tree.nodes:
            if n.bl_idname == "ShaderNodeOutputMaterial" and n.target in ("ALL", "CYCLES"):
                if out is None or n.is_active_output:
                    out = n
        if out is None or not out.inputs["Surface"].is_linked:
            notes.append("no surface shader (grey diffuse)")
            return dict(FALLBACK)
        node = _source(out.inputs["Surface"])
        return self._shader(node, mat, notes)

    def _shader(self, node, mat, notes) -> dict:
        t = node.bl_idname if node is not None else None
        if t == "ShaderNodeMixShader":
            a, b = (self._shader_or_nothing(_source(node.inputs[k]), mat, notes) for k in (1, 2))
            nodes, link = None, None
            if node.inputs[0].is_linked:
                pb = self._builder(mat)
                link = program_input(pb, node.inputs[0])
                nodes = pb.nodes
            return closures.mix(a, b, _float(node.inputs[0]), nodes, link, note=notes.append)
        if t == "ShaderNodeAddShader":
            a, b = (self._shader_or_nothing(_source(node.inputs[k]), mat, notes) for k in (0, 1))
            return closures.add(a, b, note=notes.append)
        if t == "ShaderNodeBsdfTransparent":
            if min(_color(node.inputs["Color"])) < 1.0:
                notes.append("Transparent BSDF colour is not supported (white used)")
            return dict(closures.TRANSPARENT)
        if t == "ShaderNodeHoldout":
            notes.append("Holdout is not supported (transparent used)")
            return dict(closures.TRANSPARENT)
        if t == "ShaderNodeBsdfPrincipled":
            return self._principled(node, mat, notes)
        if t == "ShaderNodeBsdfDiffuse":
            d = {"type": "diffuse", "base_color": _clamp01(_color(node.inputs["Color"]))}
            if not self._program(mat, d, {"base_color": node.inputs["Color"],
                                          "normal": node.inputs.get("Normal")}):
                self._texture_on(node.inputs["Color"], d, notes)
            return d
        if t in ("ShaderNodeBsdfGlossy", "ShaderNodeBsdfAnisotropic"):
            d = {"type": "conductor", "base_color": _clamp01(_color(node.inputs["Color"])),
                 "roughness": _unit(_float(node.inputs["Roughness"]))}
            if "Anisotropy" in node.inputs and _float(node.inputs["Anisotropy"]) > 0:
                d["anisotropic"] = _unit(_float(node.inputs["Anisotropy"]))
            if not self._program(mat, d, {"base_color": node.inputs["Color"],
                                          "roughness": node.inputs["Roughness"],
                                          "normal": node.inputs.get("Normal")}):
                self._texture_on(node.inputs["Color"], d, notes)
            return d
        if t == "ShaderNodeBsdfMetallic":
            d = {"type": "conductor", "roughness": _unit(_float(node.inputs["Roughness"]))}
            if getattr(node, "fresnel_type", "F82") == "PHYSICAL_CONDUCTOR":
                d["eta"] = [max(x, 1e-3) for x in _color(node.inputs["IOR"])]
                d["k"] = [max(x, 0.0) for x in _color(node.inputs["Extinction"])]
            else:
                d["base_color"] = _clamp01(_color(node.inputs["Base Color"]))
                self._texture_on(node.inputs["Base Color"], d, notes)
            return d
        if t == "ShaderNodeBsdfGlass":
            d = {"type": "dielectric", "ior": max(_float(node.inputs["IOR"]), 1e-3),
                 "roughness": _unit(_float(node.inputs["Roughness"])),
                 "transmission_color": _clamp01(_color(node.inputs["Color"]))}
            # a linked Roughness / Normal (normal map, bump) runs as the glass's program
            self._program(mat, d, {"roughness": node.inputs["Roughness"],
                                   "normal": node.inputs.get("Normal")})
            return d
        if t == "ShaderNodeEmission":
            c = _color(node.inputs["Color"])
            s = _float(node.inputs["Strength"])
            d = {"type": "diffuse", "base_color": [0.0, 0.0, 0.0],
                 "emission": [max(0.0, x * s) for x in c], "emission_two_sided": True}
            self._program(mat, d, {}, emission=(node.inputs["Color"], node.inputs["Strength"]))
            return d
        notes.append(f"unsupported shader '{node.name if node else '?'}' ({t}); grey diffuse used")
        return dict(FALLBACK)

    def _shader_or_nothing(self, node, mat, notes) -> dict:
        """A mix input's shader dict (an unlinked input adds nothing, as in Cycles)."""
        return dict(closures.NOTHING) if node is None else self._shader(node, mat, notes)

    def _builder(self, mat):
        return ProgramBuilder(f"material '{mat.name}'", self.warn, image_texture=lambda n: self.texture_id(
            n.image, f"node '{n.name}'", channel="rgba", extension=n.extension),
            material_index=getattr(mat, "pass_index", 0))

    def _program(self, mat, d, sockets, emission=None) -> bool:
        """Route the linked BSDF inputs `sockets` (slot -> socket) through a node program
        when any of them is fed by more than a plain Image Texture (which the texture keys
        carry); returns whether a program was made (it then carries every linked input).
        `emission`: the (Color, Strength) sockets of an emission; linked, they always make
        a program (its ``emission`` input: Color × Strength per point)."""
        def plain_image(sock):
            src = _source(sock)
            return (src is not None and src.bl_idname == "ShaderNodeTexImage"
                    and not src.inputs["Vector"].is_linked)

        linked = {k: s for k, s in sockets.items() if s is not None and s.is_linked}
        emits = emission is not None and any(s is not None and s.is_linked for s in emission)
        if not emits and (not linked or all(plain_image(s) for s in linked.values())):
            return False
        b = self._builder(mat)
        inputs = {}
        for slot, sock in linked.items():
            v = program_input(b, sock)
            if v is not None:
                inputs[slot] = v
        if emits:
            v = emission_input(b, *emission)
            if v is not None:
                inputs["emission"] = v
        if not inputs:
            return False
        d["nodes"] = b.nodes
        d["inputs"] = inputs
        return True

    def _principled(self, node, mat, notes) -> dict:
        i = node.inputs
        slots = {"base_color": i["Base Color"], "roughness": i["Roughness"],
                 "metallic": i["Metallic"], "alpha": i["Alpha"], "normal": i.get("Normal")}
        s = Surface()
        s.base_color = _color(i["Base Color"])
        s.metallic = _float(i["Metallic"])
        s.roughness = _float(i["Roughness"])
        s.ior = _float(i["IOR"])
        s.specular_ior_level = _float(i["Specular IOR Level"]) if "Specular IOR Level" in i else 0.5
        s.transmission = _float(i["Transmission Weight"]) if "Transmission Weight" in i else 0.0
        s.transmission_color = list(s.base_color)
        s.coat = _float(i["Coat Weight"]) if "Coat Weight" in i else 0.0
        s.coat_roughness = _float(i["Coat Roughness"]) if "Coat Roughness" in i else 0.03
        s.coat_ior = _float(i["Coat IOR"]) if "Coat IOR" in i else 1.5
        s.anisotropic = _float(i["Anisotropic"]) if "Anisotropic" in i else 0.0
        s.alpha = _float(i["Alpha"])
        if "Emission Color" in i:
            strength = _float(i["Emission Strength"])
            s.emission = [max(0.0, x * strength) for x in _color(i["Emission Color"])]
        d = to_engine_dict(s, node.name, notes)
        emission = (i["Emission Color"], i["Emission Strength"]) if "Emission Color" in i else None
        programmed = self._program(mat, d, slots, emission=emission)
        for name in ("Metallic", "IOR", "Transmission Weight", "Coat Weight",
                     "Emission Color", "Emission Strength", "Normal"):
            if programmed and name in ("Metallic", "Normal", "Emission Color", "Emission Strength"):
                continue
            if name in i and i[name].is_linked:
                notes.append(f"'{name}' is linked (its default value is used)")
        for name, default in (("Subsurface Weight", 0.0), ("Sheen Weight", 0.0), ("Thin Film Thickness", 0.0)):
            if name in i and _float(i[name]) > default:
                notes.append(f"{name} {_float(i[name]):g} not supported")
        if any(x > 0 for x in d.get("emission", [0.0])) or "emission" in d.get("inputs", {}):
            d["emission_two_sided"] = True  # Cycles' mesh emission is two-sided
        if not programmed:
            self._texture_on(i["Base Color"], d, notes)
            self._alpha_texture(i["Alpha"], d, notes)
            self._roughness_texture(i["Roughness"], d, notes)
        return d

    def _alpha_texture(self, sock, d, notes):
        """Principled Alpha from an Image Texture (its Alpha output, or its Color as a grey mask)."""
        tid = self._scalar_texture(sock, notes, color_channel="grey")
        if tid is not None:
            d.pop("alpha", None)
            d["alpha_texture"] = tid

    def _roughness_texture(self, sock, d, notes):
        """Roughness from an Image Texture (its Color as luminance, or its Alpha)."""
        if d["type"] in ("conductor", "dielectric", "principled"):
            tid = self._scalar_texture(sock, notes, color_channel="color")
            if tid is not None:
                d["roughness_texture"] = tid

    def _scalar_texture(self, sock, notes, color_channel):
        """The texture id of the Image Texture driving a scalar input (None: not linked, or
        linked to something else, which is noted)."""
        if not sock.is_linked:
            return None
        link = sock.links[0]
        src = _source(sock)
        if src is not None and src.bl_idname == "ShaderNodeTexImage" and src.image is not None:
            channel = "alpha" if link.from_socket.name == "Alpha" else color_channel
            return self.texture_id(src.image, f"node '{src.name}'", channel=channel, extension=src.extension)
        notes.append(f"'{sock.name}' is linked to {src.bl_idname if src else 'nothing'} (its default value is used)")
        return None

    def _texture_on(self, sock, d, notes):
        if not sock.is_linked:
            return
        src = _source(sock)
        if src is not None and src.bl_idname == "ShaderNodeTexImage" and src.image is not None:
            if d["type"] in ("diffuse", "conductor", "principled"):
                tid = self.texture_id(src.image, f"node '{src.name}'", extension=src.extension)
                if tid is not None:
                    d["base_color_texture"] = tid
            return
        notes.append(f"'{sock.name}' is linked to {src.bl_idname if src else 'nothing'} (its default value is used)")


#: Image Texture node extension -> engine wrap (CLIP's transparent border is approximated by clamp).
_WRAP = {"REPEAT": "repeat", "EXTEND": "clamp", "CLIP": "clamp", "MIRROR": "mirror"}


def _source(sock):
    """The node feeding an input socket (through reroutes), or None."""
    while sock.is_linked:
        link = sock.links[0]
        node = link.from_node
        if node.bl_idname == "NodeReroute":
            sock = node.inputs[0]
            continue
        return node
    return None


def _float(sock) -> float:
    return float(sock.default_value)


def _color(sock) -> list:
    v = sock.default_value
    try:
        return [float(v[0]), float(v[1]), float(v[2])]
    except TypeError:
        return [float(v)] * 3


def _clamp01(c) -> list:
    return [min(max(float(x), 0.0), 1.0) for x in c]


def _unit(x) -> float:
    return min(max(float(x), 0.0), 1.0)


_ = math
