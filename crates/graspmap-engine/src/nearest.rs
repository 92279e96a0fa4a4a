//! Points of the plane (or of space) visited in increasing distance from a
//! query point: a static k-d tree in `D` dimensions (median splits, axes in
//! turn) searched best-first
//! (Hjaltason and Samet's incremental nearest neighbour, 1999), so that a
//! caller can stop as soon as the points get too far without knowing how
//! many it needs. Hand-written: the engine depends on std, nalgebra and
//! thiserror only, and this is a hundred lines.
//!
//! Units: whatever the points are in (here the candidates' offsets divided by
//! the length scale); distances are squared.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::SVector;

/// A fixed set of points in `D` dimensions with ids, arranged for
/// nearest-first search.
#[derive(Debug, Clone)]
pub struct PointTree<const D: usize = 2> {
    /// The points in tree order: the subtree of `lo..hi` has its root at
    /// `(lo + hi) / 2`, its left part in `lo..root`, its right part in
    /// `root + 1..hi`.
    points: Vec<(SVector<f64, D>, usize)>,
    /// The bounding box `[min, max]` (per coordinate) of the subtree rooted
    /// at each index.
    boxes: Vec<[[f64; D]; 2]>,
}

impl<const D: usize> PointTree<D> {
    /// The tree of `points`, each with its id. O(N log N).
    pub fn new(points: Vec<(SVector<f64, D>, usize)>) -> Self {
        let mut tree = Self {
            boxes: vec![[[0.0; D]; 2]; points.len()],
            points,
        };
        let n = tree.points.len();
        tree.build(0, n, 0);
        tree
    }

    fn build(&mut self, lo: usize, hi: usize, axis: usize) {
        if lo >= hi {
            return;
        }
        let root = (lo + hi) / 2;
        let part = &mut self.points[lo..hi];
        part.select_nth_unstable_by(root - lo, |a, b| a.0[axis].total_cmp(&b.0[axis]));
        let mut bounds = [[f64::INFINITY; D], [f64::NEG_INFINITY; D]];
        for (p, _) in part.iter() {
            for d in 0..D {
                bounds[0][d] = bounds[0][d].min(p[d]);
                bounds[1][d] = bounds[1][d].max(p[d]);
            }
        }
        self.boxes[root] = bounds;
        self.build(lo, root, (axis + 1) % D);
        self.build(root + 1, hi, (axis + 1) % D);
    }

    /// The points' ids and squared distances from `query`, nearest first
    /// (ties in no particular order). Each step costs O(log N).
    pub fn nearest_first(&self, query: SVector<f64, D>) -> NearestFirst<'_, D> {
        let mut heap = BinaryHeap::new();
        if !self.points.is_empty() {
            heap.push(self.subtree(query, 0, self.points.len()));
        }
        NearestFirst {
            tree: self,
            query,
            heap,
        }
    }

    /// The heap entry of the subtree `lo..hi` (non-empty): its box's
    /// squared distance from `query`, a lower bound for its points'.
    fn subtree(&self, query: SVector<f64, D>, lo: usize, hi: usize) -> Entry {
        let [low, high] = &self.boxes[(lo + hi) / 2];
        let mut distance2 = 0.0;
        for d in 0..D {
            let gap = (low[d] - query[d]).max(query[d] - high[d]).max(0.0);
            distance2 += gap * gap;
        }
        Entry {
            distance2,
            item: Item::Subtree { lo, hi },
        }
    }
}

/// The iterator of [`PointTree::nearest_first`]: `(id, squared distance)`.
#[derive(Debug)]
pub struct NearestFirst<'a, const D: usize> {
    tree: &'a PointTree<D>,
    query: SVector<f64, D>,
    heap: BinaryHeap<Entry>,
}

#[derive(Debug, Clone, Copy)]
enum Item {
    Subtree { lo: usize, hi: usize },
    Point(usize),
}

/// An entry of the search's queue, the nearest on top.
#[derive(Debug, Clone, Copy)]
struct Entry {
    distance2: f64,
    item: Item,
}

impl PartialEq for Entry {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    /// Reversed, so that `BinaryHeap` (a max-heap) pops the nearest first.
    fn cmp(&self, other: &Self) -> Ordering {
        other.distance2.total_cmp(&self.distance2)
    }
}

impl<const D: usize> Iterator for NearestFirst<'_, D> {
    type Item = (usize, f64);

    fn next(&mut self) -> Option<(usize, f64)> {
        // A box's distance is at most that of any point inside it (the
        // rounded differences and sums are monotone), so a point popped
        // before every box and point left is the nearest left.
        while let Some(entry) = self.heap.pop() {
            match entry.item {
                Item::Point(i) => return Some((self.tree.points[i].1, entry.distance2)),
                Item::Subtree { lo, hi } => {
                    let root = (lo + hi) / 2;
                    let p = self.tree.points[root].0;
                    self.heap.push(Entry {
                        distance2: (p - self.query).norm_squared(),
                        item: Item::Point(root),
                    });
                    for (a, b) in [(lo, root), (root + 1, hi)] {
                        if a < b {
                            self.heap.push(self.tree.subtree(self.query, a, b));
                        }
                    }
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn every_point_comes_once_nearest_first(
            // Coarse coordinates make ties and coincident points common.
            pts in prop::collection::vec((0i32..8, 0i32..8), 0..60),
            query in (-2.0f64..10.0, -2.0f64..10.0),
        ) {
            let points: Vec<(Vector2<f64>, usize)> = pts
                .iter()
                .enumerate()
                .map(|(i, &(x, y))| (Vector2::new(f64::from(x) * 0.5, f64::from(y) * 0.5), i))
                .collect();
            let query = Vector2::new(query.0, query.1);
            let tree = PointTree::new(points.clone());
            let seen: Vec<(usize, f64)> = tree.nearest_first(query).collect();
            prop_assert_eq!(seen.len(), points.len());
            let mut ids: Vec<usize> = seen.iter().map(|s| s.0).collect();
            ids.sort_unstable();
            prop_assert_eq!(ids, (0..points.len()).collect::<Vec<_>>());
            for pair in seen.windows(2) {
                prop_assert!(pair[0].1 <= pair[1].1, "{:?}", pair);
            }
            for (id, d2) in seen {
                prop_assert_eq!(d2, (points[id].0 - query).norm_squared());
            }
        }

        #[test]
        fn every_point_of_space_comes_once_nearest_first(
            pts in prop::collection::vec((0i32..5, 0i32..5, 0i32..5), 0..60),
            query in (-2.0f64..6.0, -2.0f64..6.0, -2.0f64..6.0),
        ) {
            let points: Vec<(Vector3<f64>, usize)> = pts
                .iter()
                .enumerate()
                .map(|(i, &(x, y, z))| (Vector3::new(f64::from(x), f64::from(y), f64::from(z)) * 0.5, i))
                .collect();
            let query = Vector3::new(query.0, query.1, query.2);
            let tree = PointTree::new(points.clone());
            let seen: Vec<(usize, f64)> = tree.nearest_first(query).collect();
            let mut ids: Vec<usize> = seen.iter().map(|s| s.0).collect();
            ids.sort_unstable();
            prop_assert_eq!(ids, (0..points.len()).collect::<Vec<_>>());
            for pair in seen.windows(2) {
                prop_assert!(pair[0].1 <= pair[1].1, "{:?}", pair);
            }
            for (id, d2) in seen {
                prop_assert_eq!(d2, (points[id].0 - query).norm_squared());
            }
        }
    }
}
