//! The record store: an octree with fast incremental insertion and the
//! query "all records whose sphere covers p" (the lecture's LookUpRecordsMR).
//!
//! A record of reach ρ (the distance where its weight reaches 0) is stored
//! at the level whose nodes have half-size ≥ ρ > half-size / 2, in every
//! node of that level its sphere overlaps. A point p inside the sphere lies
//! in one of those nodes, so the lookup — from the root down the child
//! containing p, testing each node's records — finds every record covering p.

use glam::Vec3;

const NONE: u32 = u32::MAX;
/// Deepest level (node half-size = root half / 2^MAX_DEPTH).
const MAX_DEPTH: u32 = 20;

#[derive(Clone, Debug)]
struct Node {
    center: Vec3,
    half: f32,
    children: [u32; 8],
    records: Vec<u32>,
}

#[derive(Clone, Debug)]
pub struct Octree {
    nodes: Vec<Node>,
}

impl Octree {
    /// An empty tree whose root is the cube (center, half); points outside
    /// it are still found (they walk the root's records), records outside
    /// are kept at the root.
    pub fn new(center: Vec3, half: f32) -> Octree {
        let half = if half.is_finite() && half > 0.0 {
            half
        } else {
            1.0
        };
        Octree {
            nodes: vec![Node {
                center,
                half,
                children: [NONE; 8],
                records: Vec::new(),
            }],
        }
    }

    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Depth whose nodes have half-size ≥ reach > half-size / 2.
    fn level_for(&self, reach: f32) -> u32 {
        let mut half = self.nodes[0].half;
        let mut depth = 0;
        while depth < MAX_DEPTH && half * 0.5 >= reach {
            half *= 0.5;
            depth += 1;
        }
        depth
    }

    /// Insert record `id` with centre `p` and reach `reach`.
    pub fn insert(&mut self, id: u32, p: Vec3, reach: f32) {
        let root = &self.nodes[0];
        let inside = (p - root.center).abs().max_element() <= root.half;
        if !inside || !(reach > 0.0) || !reach.is_finite() {
            self.nodes[0].records.push(id);
            return;
        }
        let target = self.level_for(reach);
        self.insert_rec(0, 0, target, id, p, reach);
    }

    fn insert_rec(&mut self, node: u32, depth: u32, target: u32, id: u32, p: Vec3, reach: f32) {
        if depth == target {
            self.nodes[node as usize].records.push(id);
            return;
        }
        let (c, h) = {
            let n = &self.nodes[node as usize];
            (n.center, n.half)
        };
        let ch = h * 0.5;
        for oct in 0..8u32 {
            let cc = c + Vec3::new(
                if oct & 1 != 0 { ch } else { -ch },
                if oct & 2 != 0 { ch } else { -ch },
                if oct & 4 != 0 { ch } else { -ch },
            );
            if !sphere_overlaps_box(p, reach, cc, ch) {
                continue;
            }
            let child = match self.nodes[node as usize].children[oct as usize] {
                NONE => {
                    let i = self.nodes.len() as u32;
                    self.nodes.push(Node {
                        center: cc,
                        half: ch,
                        children: [NONE; 8],
                        records: Vec::new(),
                    });
                    self.nodes[node as usize].children[oct as usize] = i;
                    i
                }
                i => i,
            };
            self.insert_rec(child, depth + 1, target, id, p, reach);
        }
    }

    /// LookUpRecordsMR: call `f` with every record stored in the nodes on the
    /// path from the root down the children containing `p` (a superset of
    /// the records covering p; the caller tests the weight).
    #[inline]
    pub fn candidates(&self, p: Vec3, mut f: impl FnMut(u32)) {
        let mut node = 0u32;
        loop {
            let n = &self.nodes[node as usize];
            for &r in &n.records {
                f(r);
            }
            let oct = (p.x > n.center.x) as usize
                | ((p.y > n.center.y) as usize) << 1
                | ((p.z > n.center.z) as usize) << 2;
            let next = n.children[oct];
            if next == NONE {
                return;
            }
            node = next;
        }
    }
}

#[inline]
fn sphere_overlaps_box(p: Vec3, r: f32, c: Vec3, half: f32) -> bool {
    let d = ((p - c).abs() - Vec3::splat(half)).max(Vec3::ZERO);
    d.length_squared() <= r * r
}
