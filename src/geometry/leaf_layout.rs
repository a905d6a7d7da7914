//! Triangles stored in the leaves' own order: every wide node's leaf
//! children (≤ 24 primitives, contiguous from its `prim_base`) get
//! their vertices copied into 4-wide packets starting at a packet boundary,
//! and the node's base is rewritten to that slot. A hit then needs no index
//! indirection; slot → original triangle is one array.

use super::packet::TriPacket;
use super::wide_node::WideNode;
use obvhs::triangle::Triangle;
use rayon::prelude::*;

pub struct LeafLayout {
    pub packets: Vec<TriPacket>,
    /// Per slot (4 per packet): the caller's id of the triangle, u32::MAX for padding.
    pub ids: Vec<u32>,
}

/// Nodes packed per task (a fixed split, so the result does not depend on the
/// thread count; the chunks' packets are concatenated in node order, which is
/// the order one pass over all nodes makes).
const CHUNK: usize = 2048;

/// Rewrites the nodes' `prim_base` and the leaf children's offsets to slots
/// of the returned layout. `prim_indices` is the build's primitive per leaf
/// slot; `tris[p]` and `ids[p]` are primitive p of the build. A node's leaf children (1–3 triangles each) are
/// placed first-fit, largest first, into its packets so that no child
/// straddles two packets: a hit child costs one packet test.
pub fn pack_leaves(
    nodes: &mut [WideNode],
    prim_indices: &[u32],
    tris: &[Triangle],
    ids: &[u32],
) -> LeafLayout {
    let parts: Vec<LeafLayout> = nodes
        .par_chunks_mut(CHUNK)
        .map(|chunk| {
            let mut part = LeafLayout {
                packets: Vec::with_capacity(chunk.len() * 3),
                ids: Vec::with_capacity(chunk.len() * 12),
            };
            for n in chunk.iter_mut() {
                pack_node(n, prim_indices, tris, ids, &mut part);
            }
            part
        })
        .collect();
    // chunk k's packets start after those of the chunks before it
    let mut firsts = Vec::with_capacity(parts.len());
    let mut total = 0;
    for p in &parts {
        firsts.push(total);
        total += p.packets.len();
    }
    nodes
        .par_chunks_mut(CHUNK)
        .zip(&firsts)
        .for_each(|(chunk, &first)| {
            for n in chunk.iter_mut().filter(|n| has_leaves(n)) {
                n.prim_base += (first * 4) as u32;
            }
        });
    let mut packets = Vec::with_capacity(total);
    let mut slot_ids = Vec::with_capacity(total * 4);
    for p in parts {
        packets.extend_from_slice(&p.packets);
        slot_ids.extend_from_slice(&p.ids);
    }
    LeafLayout {
        packets,
        ids: slot_ids,
    }
}

fn is_leaf_child(n: &WideNode, c: usize) -> bool {
    n.meta[c] != 0 && n.imask & (1 << c) == 0
}

fn has_leaves(n: &WideNode) -> bool {
    (0..8).any(|c| is_leaf_child(n, c))
}

/// One node's leaf children into new packets at the end of `out`; its base
/// becomes their first slot (counted from the start of `out`).
fn pack_node(
    n: &mut WideNode,
    prim_indices: &[u32],
    tris: &[Triangle],
    ids: &[u32],
    out: &mut LeafLayout,
) {
    let (packets, slot_ids) = (&mut out.packets, &mut out.ids);
    // (size, child) of the leaf children, largest first (fixed arrays: no
    // allocation per node)
    let mut leaves = [(0u32, 0usize); 8];
    let mut count = 0;
    for c in 0..8 {
        if is_leaf_child(n, c) {
            leaves[count] = ((n.meta[c] >> 5).count_ones(), c);
            count += 1;
        }
    }
    if count == 0 {
        return;
    }
    let leaves = &mut leaves[..count];
    leaves.sort_unstable_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
    let first = packets.len();
    let mut fill = [0u32; 8];
    let mut packets_here = 0;
    let old = n.prim_base as usize;
    for &(size, c) in leaves.iter() {
        let k = match fill[..packets_here].iter().position(|&f| f + size <= 4) {
            Some(k) => k,
            None => {
                packets_here += 1;
                packets.push(TriPacket::EMPTY);
                slot_ids.extend([u32::MAX; 4]);
                packets_here - 1
            }
        };
        let m = n.meta[c];
        let from = old + (m & 31) as usize;
        let lane0 = fill[k] as usize;
        for i in 0..size as usize {
            let p = prim_indices[from + i] as usize;
            let t = &tris[p];
            packets[first + k].set(lane0 + i, [t.v0, t.v1, t.v2]);
            slot_ids[(first + k) * 4 + lane0 + i] = ids[p];
        }
        n.meta[c] = (m & 0b1110_0000) | (4 * k + lane0) as u8;
        fill[k] += size;
    }
    n.prim_base = (first * 4) as u32;
}
