"""Shader mixes as engine material dicts: Mix Shader, Add Shader, Transparent BSDF.

Shared by the Blender add-on (``blender_addon/materials.py``) and the MaterialX route
(``mtlx_program.py``: ``ND_mix_surfaceshader`` / ``ND_add_surfaceshader``) so both produce
the same dict. The engine's rules (README, "Shader mixes"): a ``mix`` is (1 − fac)·A + fac·B
with fac clamped to [0, 1], an ``add`` is A + B (not clamped, as in Cycles), and a
``transparent`` leaf becomes stochastic cut-out coverage. A per-hit factor comes as a node
program (``nodes`` + ``inputs: {"fac": link}``). A leaf's own ``normal`` program input (a
Normal Map / Bump on one shader of the mix) stays on the leaf: the engine evaluates that leaf
about its own normal, the others about the hit's (as Cycles gives every closure its own N).
"""

from __future__ import annotations

#: the closure of an unlinked shader socket: nothing (Cycles adds no closure)
NOTHING = {"type": "diffuse", "base_color": [0.0, 0.0, 0.0]}
TRANSPARENT = {"type": "transparent"}


def emits(d: dict) -> bool:
    """Whether a material dict (a mix included) emits anything (constant or per point)."""
    if any(float(x) > 0 for x in d.get("emission", [0.0])) or "emission" in d.get("inputs", {}):
        return True
    return any(emits(c) for c in d.get("shaders", []))


def leaf(d: dict, note=None) -> dict:
    """A shader inside a mix: its alpha becomes mix(transparent, shader, α) (the engine's
    cut-outs are per material, not per leaf): a constant α as the factor, an alpha texture or
    a programmed alpha as a per-hit factor (``_alpha_program``). ``note`` is kept for the
    callers (nothing is dropped here any more)."""
    d = dict(d)
    alpha = float(d.pop("alpha", 1.0))
    driven = _alpha_program(d, alpha)
    if driven is not None:
        # (an emitting leaf too: the engine passes rays straight through the transparent
        # share of an emitter and weighs its emission by the alpha, as Cycles)
        nodes, link = driven
        return {"type": "mix", "shaders": [dict(TRANSPARENT), d], "fac": max(min(alpha, 1.0), 0.0),
                "nodes": nodes, "inputs": {"fac": link}}
    if alpha < 1.0:
        return {"type": "mix", "shaders": [dict(TRANSPARENT), d], "fac": max(alpha, 0.0)}
    return d


def _alpha_program(d: dict, alpha: float):
    """(nodes, link) of the per-hit alpha of leaf ``d`` (removed from ``d``), or None when its
    alpha is constant: an ``alpha_texture`` (its alpha channel × α, as the engine reads it), or
    the leaf program's ``alpha`` input (the program's nodes copied for the factor)."""
    tex = d.pop("alpha_texture", None)
    inputs = dict(d.get("inputs", {}))
    link = inputs.pop("alpha", None)
    if tex is not None:
        nodes = [{"type": "tex_image", "texture": tex}]
        if alpha != 1.0:
            nodes.append({"type": "math", "operation": "multiply", "inputs": {"value": [0, "alpha"], "value_001": alpha}})
            return nodes, [1, "value"]
        return nodes, [0, "alpha"]
    if link is None:
        return None
    nodes = list(d.get("nodes", []))
    if inputs:
        d["inputs"] = inputs
    else:
        d.pop("inputs", None)
        d.pop("nodes", None)
    return (nodes, link) if isinstance(link, list) else None


def mix(a: dict, b: dict, fac: float, nodes=None, fac_link=None, note=None) -> dict:
    """(1 − fac)·a + fac·b; ``fac_link`` (a program link into ``nodes``) drives the factor
    per hit (an emissive side's emission is then weighed per point, as Cycles does)."""
    a, b = leaf(a, note), leaf(b, note)
    d = {"type": "mix", "shaders": [a, b], "fac": min(max(float(fac), 0.0), 1.0)}
    if fac_link is not None:
        d["nodes"] = list(nodes or [])
        d["inputs"] = {"fac": fac_link}
    return d


def add(a: dict, b: dict, note=None) -> dict:
    """a + b."""
    return {"type": "add", "shaders": [leaf(a, note), leaf(b, note)]}
