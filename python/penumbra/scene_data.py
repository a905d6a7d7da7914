"""A renderer-neutral description of a scene: flat numpy arrays plus small dicts.

This is what the USD loader (and later the Blender exporter) produces, what
``penumbra.Scene`` is built from, and what the Mitsuba 3 anchor renders, so
that every renderer sees exactly the same arrays.

World space is Z-up, metres. Dict keys are the engine's (see README, "Scene
dictionaries"); the Rust side rejects unknown keys.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class MeshData:
    name: str
    positions: np.ndarray  # float32 [V, 3]
    indices: np.ndarray  # uint32 [T, 3]
    normals: Optional[np.ndarray] = None  # float32 [V, 3] per vertex or [T, 3, 3] per corner
    uvs: Optional[np.ndarray] = None  # float32 [V, 2] or [T, 3, 2]
    material_ids: Optional[np.ndarray] = None  # uint32 [T], indices into SceneData.materials
    colors: Optional[np.ndarray] = None  # float32 [V, 3] or [T, 3, 3]: a colour attribute (displayColor)


@dataclass
class InstanceData:
    mesh: int  # index into SceneData.meshes
    transform: np.ndarray  # float64 [4, 4], column vectors: p' = M @ p
    name: str
    visibility: Optional[dict] = None  # ray visibility / holdout (engine keys); None: all visible


@dataclass
class SceneData:
    meshes: list[MeshData] = field(default_factory=list)
    instances: list[InstanceData] = field(default_factory=list)
    materials: list[tuple[str, dict]] = field(default_factory=list)
    lights: list[tuple[str, dict]] = field(default_factory=list)
    camera: Optional[dict] = None
    environment: Optional[dict] = None
    resolution: Optional[tuple[int, int]] = None  # (width, height) if the file says
    warnings: list[str] = field(default_factory=list)
    # (name, float32 [H, W] or [H, W, C] linear, top row first, wrap "repeat" | "clamp" | "mirror");
    # the list index is the texture id used by materials' base_color_texture and the environment.
    textures: list[tuple[str, np.ndarray, str]] = field(default_factory=list)

    def build(self):
        """Create a ``penumbra.Scene`` from these arrays and dicts (textures first: id = list index)."""
        from . import _core

        scene = _core.Scene()
        for k, (name, pixels, wrap) in enumerate(self.textures):
            tid = scene.add_texture(name, pixels, wrap=wrap)
            if tid != k:
                raise RuntimeError(f"texture {name!r} got id {tid}, expected {k} (textures must be added first)")
        for name, mat in self.materials:
            scene.add_material(name, mat)
        mesh_ids = []
        for m in self.meshes:
            mesh_ids.append(
                scene.add_mesh(
                    m.name,
                    m.positions,
                    m.indices,
                    normals=m.normals,
                    uvs=m.uvs,
                    material_ids=m.material_ids,
                    colors=m.colors,
                )
            )
        for inst in self.instances:
            scene.add_instance(mesh_ids[inst.mesh], inst.transform, inst.name, visibility=inst.visibility)
        for name, light in self.lights:
            scene.add_light(name, light)
        if self.camera is not None:
            scene.set_camera(self.camera)
        if self.environment is not None:
            scene.set_environment(self.environment)
        return scene
