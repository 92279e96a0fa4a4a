//! Points of the plane visited in increasing distance from a query point: a
//! static 2-d tree (median splits, alternating axes) searched best-first
//! (Hjaltason and Samet's incremental nearest neighbour, 1999), so that a
//! caller can stop as soon as the points get too far without knowing how
//! many it needs. Hand-written: the engine depends on std, nalgebra and
//! thiserror only, and this is a hundred lines.
//!
//! Units: whatever the points are in (here the candidates' offsets divided by
//! the length scale); distances are squared.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Vector2;

/// A fixed set of points with ids, arranged for nearest-first search.
#[derive(Debug, Clone)]
pub struct PointTree {
    /// The points in tree order: the subtree of `lo..hi` has its root at
    /// `(lo + hi) / 2`, its left part in `lo..root`, its right part in
    /// `root + 1..hi`.
    points: Vec<(Vector2<f64>, usize)>,
    /// The bounding box `[x_min, y_min, x_max, y_max]` of the subtree rooted
    /// at each index.
    boxes: Vec<[f64; 4]>,
}

impl PointTree {
    /// The tree of `points`, each with its id. O(N log N).
    pub fn new(points: Vec<(Vector2<f64>, usize)>) -> Self {
        let mut tree = Self {
            boxes: vec![[0.0; 4]; points.len()],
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
        let mut bounds = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for (p, _) in part.iter() {
            bounds = [
                bounds[0].min(p.x),
                bounds[1].min(p.y),
                bounds[2].max(p.x),
                bounds[3].max(p.y),
            ];
        }
        self.boxes[root] = bounds;
        self.build(lo, root, 1 - axis);
        self.build(root + 1, hi, 1 - axis);
    }

    /// The points' ids and squared distances from `query`, nearest first
    /// (ties in no particular order). Each step costs O(log N).
    pub fn nearest_first(&self, query: Vector2<f64>) -> NearestFirst<'_> {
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
    fn subtree(&self, query: Vector2<f64>, lo: usize, hi: usize) -> Entry {
        let [x0, y0, x1, y1] = self.boxes[(lo + hi) / 2];
        let dx = (x0 - query.x).max(query.x - x1).max(0.0);
        let dy = (y0 - query.y).max(query.y - y1).max(0.0);
        Entry {
            distance2: dx * dx + dy * dy,
            item: Item::Subtree { lo, hi },
        }
    }
}

/// The iterator of [`PointTree::nearest_first`]: `(id, squared distance)`.
#[derive(Debug)]
pub struct NearestFirst<'a> {
    tree: &'a PointTree,
    query: Vector2<f64>,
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

impl Iterator for NearestFirst<'_> {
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
    }
}
