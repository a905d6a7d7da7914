//! Triangles stored in the leaves' own order: every CwBvh node's leaf
//! children (≤ 24 primitives, contiguous from its `primitive_base_idx`) get
//! their vertices copied into 4-wide packets starting at a packet boundary,
//! and the node's base is rewritten to that slot. A hit then needs no index
//! indirection; slot → original triangle is one array.

use super::packet::TriPacket;
use glam::Vec3A;
use obvhs::cwbvh::CwBvh;

pub struct LeafLayout {
    pub packets: Vec<TriPacket>,
    /// Per slot (4 per packet): the caller's id of the triangle, u32::MAX for padding.
    pub ids: Vec<u32>,
}

/// Rewrites `bvh.nodes[..].primitive_base_idx` to slots of the returned
/// layout. `tris[p]` and `ids[p]` are primitive p of the build.
pub fn pack_leaves(bvh: &mut CwBvh, tris: &[[Vec3A; 3]], ids: &[u32]) -> LeafLayout {
    let mut packets = Vec::with_capacity(tris.len() / 3 + 1);
    let mut slot_ids = Vec::with_capacity(tris.len() * 4 / 3 + 4);
    for n in bvh.nodes.iter_mut() {
        let mut count = 0u32;
        for c in 0..8 {
            let m = n.child_meta[c];
            if m != 0 && n.imask & (1 << c) == 0 {
                count = count.max((m & 31) as u32 + (m >> 5).count_ones());
            }
        }
        if count == 0 {
            continue;
        }
        let old = n.primitive_base_idx as usize;
        n.primitive_base_idx = (packets.len() * 4) as u32;
        for k in 0..count.div_ceil(4) as usize {
            let mut pk = TriPacket::EMPTY;
            for lane in 0..4 {
                let i = 4 * k + lane;
                if i < count as usize {
                    let p = bvh.primitive_indices[old + i] as usize;
                    pk.set(lane, tris[p]);
                    slot_ids.push(ids[p]);
                } else {
                    slot_ids.push(u32::MAX);
                }
            }
            packets.push(pk);
        }
    }
    LeafLayout {
        packets,
        ids: slot_ids,
    }
}
