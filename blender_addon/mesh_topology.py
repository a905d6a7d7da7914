"""Blender's edges and vertex normals for meshes whose materials read the Geometry node's
Pointiness or Random Per Island: Cycles computes both from them (the engine's
``Scene.set_mesh_edges``), so the engine gets the same islands and the same curvature."""

import numpy as np

#: Geometry outputs computed from the mesh's edges
TOPOLOGY_OUTPUTS = ("Pointiness", "Random Per Island")


def _reads_topology(tree, seen) -> bool:
    if tree is None or tree.as_pointer() in seen:
        return False
    seen.add(tree.as_pointer())
    for n in tree.nodes:
        if n.bl_idname == "ShaderNodeNewGeometry":
            if any(s.is_linked for s in n.outputs if s.name in TOPOLOGY_OUTPUTS):
                return True
        elif getattr(n, "node_tree", None) is not None and _reads_topology(n.node_tree, seen):
            return True
    return False


def reads_topology(obj) -> bool:
    """Whether a material of `obj` links Geometry's Pointiness or Random Per Island."""
    seen: set = set()
    return any(s.material is not None and _reads_topology(s.material.node_tree, seen)
               for s in obj.material_slots)


def send_edges(scene, mesh_id: int, obj):
    """Give mesh `mesh_id` (made from `obj`'s evaluated mesh) Blender's edges and vertex
    normals, when its materials read them."""
    if not reads_topology(obj):
        return
    me = obj.to_mesh()
    try:
        if me is None:
            return
        e = np.empty(len(me.edges) * 2, dtype=np.int32)
        me.edges.foreach_get("vertices", e)
        vn = np.empty(len(me.vertices) * 3, dtype=np.float32)
        if hasattr(me, "vertex_normals"):
            me.vertex_normals.foreach_get("vector", vn)
        else:  # Blender < 3.5
            me.vertices.foreach_get("normal", vn)
        scene.set_mesh_edges(mesh_id, e.reshape(-1, 2).astype(np.uint32), vertex_normals=vn.reshape(-1, 3))
    finally:
        obj.to_mesh_clear()
