//! A balanced 3-d tree over points, stored implicitly: the items are
//! reordered so that the median of every range `[lo, hi)` sits at
//! `(lo + hi) / 2`; a compact node array (position and split axis, 16 bytes)
//! in the same order is all a traversal reads. No pointers.
//!
//! Queries: every item within a radius, and the k nearest within a maximum
//! radius. Building is deterministic (the same input order gives the same
//! tree at any thread count: subranges are independent), and query results
//! are ordered by (distance, position in the tree), so ties never depend on
//! the traversal.

use glam::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Something with a position.
pub trait Positioned {
    fn position(&self) -> Vec3;
}

impl Positioned for Vec3 {
    fn position(&self) -> Vec3 {
        *self
    }
}

pub struct KdTree<T> {
    items: Vec<T>,
    /// Positions in tree order with the split axis in `w` (the only data a
    /// traversal touches: 16 bytes per node, cache-friendly).
    nodes: Vec<glam::Vec4>,
}

/// Below this many items a subrange is built on the current thread.
const PAR_BUILD: usize = 1 << 14;

impl<T: Positioned + Send> KdTree<T> {
    /// Build over `items` (reordered in place).
    pub fn build(items: Vec<T>) -> KdTree<T> {
        match Self::build_checked(items, &|| false) {
            Some(t) => t,
            None => unreachable!("an unchecked build is not stopped"),
        }
    }

    /// [`Self::build`], asking `stop` before every subrange of more than [`PAR_BUILD`]
    /// items (the time budget, the cancel flag); None once it said so. The tree is the
    /// same as [`Self::build`]'s when not stopped.
    pub fn build_checked(mut items: Vec<T>, stop: &(dyn Fn() -> bool + Sync)) -> Option<KdTree<T>> {
        let mut axis = vec![0u8; items.len()];
        let (lo, hi) = bounds(&items);
        if stop() || !build_range(&mut items, &mut axis, lo, hi, stop) {
            return None;
        }
        let nodes = items
            .iter()
            .zip(&axis)
            .map(|(it, &a)| it.position().extend(a as f32))
            .collect();
        Some(KdTree { items, nodes })
    }
}

impl<T> KdTree<T> {
    pub fn len(&self) -> usize {
        self.items.len()
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
    /// The items in tree order.
    pub fn items(&self) -> &[T] {
        &self.items
    }
    /// Bytes held: the items plus a 16-byte node each.
    pub fn bytes(&self) -> usize {
        self.items.len() * (std::mem::size_of::<T>() + 16)
    }
}

fn bounds<T: Positioned>(items: &[T]) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for it in items {
        let p = it.position();
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}

/// False when `stop` cut the build (asked before each subrange of more than [`PAR_BUILD`]).
fn build_range<T: Positioned + Send>(
    items: &mut [T],
    axis: &mut [u8],
    lo: Vec3,
    hi: Vec3,
    stop: &(dyn Fn() -> bool + Sync),
) -> bool {
    let n = items.len();
    if n <= 1 {
        return true;
    }
    if n > PAR_BUILD && stop() {
        return false;
    }
    let ext = hi - lo;
    let a = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let mid = n / 2;
    items.select_nth_unstable_by(mid, |p, q| {
        p.position()[a]
            .partial_cmp(&q.position()[a])
            .unwrap_or(Ordering::Equal)
    });
    axis[mid] = a as u8;
    let split = items[mid].position()[a];
    let (mut hi_l, mut lo_r) = (hi, lo);
    hi_l[a] = split;
    lo_r[a] = split;
    let (il, rest) = items.split_at_mut(mid);
    let ir = &mut rest[1..];
    let (al, arest) = axis.split_at_mut(mid);
    let ar = &mut arest[1..];
    if n > PAR_BUILD {
        let (a, b) = rayon::join(
            || build_range(il, al, lo, hi_l, stop),
            || build_range(ir, ar, lo_r, hi, stop),
        );
        a && b
    } else {
        build_range(il, al, lo, hi_l, stop) && build_range(ir, ar, lo_r, hi, stop)
    }
}

/// Reusable state of k-nearest queries: the result buffer and the radius
/// hint carried from one query to the next.
#[derive(Clone, Debug, Default)]
pub struct KnnScratch {
    pub found: Vec<Found>,
    pub hint: f32,
}

/// Ranges this small are scanned linearly.
const LEAF: usize = 8;

/// A found item: squared distance and index into [`KdTree::items`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    pub d2: f32,
    pub index: u32,
}

impl Eq for Found {}
impl Ord for Found {
    fn cmp(&self, o: &Self) -> Ordering {
        self.d2.total_cmp(&o.d2).then(self.index.cmp(&o.index))
    }
}
impl PartialOrd for Found {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl<T: Positioned> KdTree<T> {
    /// Call `f(index, d2)` for every item with |p − q|² ≤ r², in tree order.
    pub fn for_each_within(&self, q: Vec3, r: f32, mut f: impl FnMut(u32, f32)) {
        let r2 = r * r;
        if self.items.is_empty() || !(r2 >= 0.0) {
            return;
        }
        self.within(0, self.items.len(), q, r2, &mut f);
    }

    fn within(&self, lo: usize, hi: usize, q: Vec3, r2: f32, f: &mut impl FnMut(u32, f32)) {
        if hi - lo <= LEAF {
            // small ranges: a linear scan in tree order (the order the recursion would visit is irrelevant: results are sorted or summed)
            for i in lo..hi {
                let d2 = (self.nodes[i].truncate() - q).length_squared();
                if d2 <= r2 {
                    f(i as u32, d2);
                }
            }
            return;
        }
        let mid = (lo + hi) / 2;
        let node = self.nodes[mid];
        let p = node.truncate();
        let d2 = (p - q).length_squared();
        let a = node.w as usize;
        let delta = q[a] - p[a];
        let (near, far) = if delta <= 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.within(near.0, near.1, q, r2, f);
        if d2 <= r2 {
            f(mid as u32, d2);
        }
        if delta * delta <= r2 {
            self.within(far.0, far.1, q, r2, f);
        }
    }

    /// Every item within radius `r`, sorted by (distance, index).
    pub fn within_sorted(&self, q: Vec3, r: f32) -> Vec<Found> {
        let mut v = Vec::new();
        self.for_each_within(q, r, |index, d2| v.push(Found { d2, index }));
        v.sort_unstable();
        v
    }

    /// The `k` nearest items within `max_r` (use `f32::INFINITY` for no
    /// limit) into `out`, sorted by (distance, index).
    pub fn knn(&self, q: Vec3, k: usize, max_r: f32, out: &mut Vec<Found>) {
        out.clear();
        if k == 0 || self.items.is_empty() {
            return;
        }
        let mut heap: BinaryHeap<Found> = BinaryHeap::with_capacity(k + 1);
        let r2 = if max_r.is_finite() {
            max_r * max_r
        } else {
            f32::INFINITY
        };
        self.knn_rec(0, self.items.len(), q, k, r2, &mut heap);
        out.extend(heap.into_sorted_vec());
    }

    /// The same result as [`KdTree::knn`], found by radius searches that
    /// start at `hint` (then double): usually much faster, since a radius
    /// search only compares distances. `hint` is updated to a good start
    /// for a nearby query (the result never depends on it).
    pub fn knn_hinted(&self, q: Vec3, k: usize, max_r: f32, out: &mut Vec<Found>, hint: &mut f32) {
        out.clear();
        let n = self.items.len();
        if k == 0 || n == 0 {
            return;
        }
        let mut r = if *hint > 0.0 && hint.is_finite() {
            hint.min(max_r)
        } else {
            // a guess from the tree's extent and size
            let (lo, hi) = (self.nodes[0].truncate(), self.nodes[0].truncate());
            let ext = self
                .nodes
                .iter()
                .step_by((n / 64).max(1))
                .fold((lo, hi), |(a, b), p| {
                    (a.min(p.truncate()), b.max(p.truncate()))
                });
            ((ext.1 - ext.0).length() * (k as f32 / n as f32).sqrt())
                .max(1e-6)
                .min(max_r)
        };
        for _ in 0..64 {
            out.clear();
            let r2 = r * r;
            self.within(0, n, q, r2, &mut |index, d2| out.push(Found { d2, index }));
            if out.len() >= k || r >= max_r || out.len() == n {
                break;
            }
            r = (r * 2.0).min(max_r);
        }
        if out.len() > k {
            out.select_nth_unstable(k - 1);
            out.truncate(k);
        }
        out.sort_unstable();
        if let Some(last) = out.last() {
            if out.len() == k {
                *hint = last.d2.sqrt() * 1.25;
            } else {
                *hint = r;
            }
        }
    }

    fn knn_rec(
        &self,
        lo: usize,
        hi: usize,
        q: Vec3,
        k: usize,
        r2: f32,
        heap: &mut BinaryHeap<Found>,
    ) {
        if hi - lo <= LEAF {
            for i in lo..hi {
                let d2 = (self.nodes[i].truncate() - q).length_squared();
                let cand = Found {
                    d2,
                    index: i as u32,
                };
                if d2 <= r2 {
                    if heap.len() < k {
                        heap.push(cand);
                    } else if heap.peek().is_some_and(|top| cand < *top) {
                        heap.pop();
                        heap.push(cand);
                    }
                }
            }
            return;
        }
        let mid = (lo + hi) / 2;
        let node = self.nodes[mid];
        let p = node.truncate();
        let a = node.w as usize;
        let delta = q[a] - p[a];
        let (near, far) = if delta <= 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.knn_rec(near.0, near.1, q, k, r2, heap);
        let bound = |heap: &BinaryHeap<Found>| {
            if heap.len() < k {
                r2
            } else {
                heap.peek().map_or(r2, |f| f.d2)
            }
        };
        let d2 = (p - q).length_squared();
        let cand = Found {
            d2,
            index: mid as u32,
        };
        if d2 <= r2 {
            if heap.len() < k {
                heap.push(cand);
            } else if heap.peek().is_some_and(|top| cand < *top) {
                heap.pop();
                heap.push(cand);
            }
        }
        if delta * delta <= bound(heap) {
            self.knn_rec(far.0, far.1, q, k, r2, heap);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicU32, Ordering};

    fn points(n: usize) -> Vec<Vec3> {
        let mut x = 0x9e37_79b9u32;
        let mut r = || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32
        };
        (0..n).map(|_| Vec3::new(r(), r(), r())).collect()
    }

    #[test]
    fn a_checked_build_stops_when_asked_and_is_the_same_tree_otherwise() {
        let pts = points(200_000);
        let plain = KdTree::build(pts.clone());
        let checked = KdTree::build_checked(pts.clone(), &|| false).unwrap();
        assert_eq!(plain.items, checked.items);
        assert_eq!(plain.nodes, checked.nodes);
        // stopped after a few subranges: None, and the stop was asked more than once
        let calls = AtomicU32::new(0);
        let stop = || calls.fetch_add(1, Ordering::Relaxed) >= 3;
        assert!(KdTree::build_checked(pts, &stop).is_none());
        assert!(calls.load(Ordering::Relaxed) >= 4);
    }
}
