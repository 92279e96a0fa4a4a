//! The Pareto front of configurations on their three terms `(c, d, r)`
//! (issue 5): the configurations that no other dominates — at least as good
//! on all three and better on one. Those are the grasps worth considering
//! whatever the weights: for any weights, the best configuration is on it.
//!
//! Kung, Luccio and Preparata's sweep: sort by `c` descending (then `d`, `r`),
//! so every dominator of a point comes before it, and keep the staircase of
//! the `(d, r)` maxima seen so far in an ordered map. O(N log N) time, O(N)
//! memory. Fronts merge: `front(A ∪ B) = front(front(A) ∪ front(B))`, so a
//! chunked sweep keeps one front per chunk.
//!
//! Terms are dimensionless, in `[0, 1]` (any finite values work).

use std::cmp::Ordering;
use std::collections::BTreeMap;

/// An `f64` ordered by `total_cmp`, as a map key.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key(f64);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The items not dominated by any other on `terms(item) = [c, d, r]`
/// (larger is better). Items with identical terms do not dominate each other
/// and are kept or dropped together. The result is ordered by `c`, `d`, `r`
/// descending, ties in input order.
pub fn front<T>(mut items: Vec<T>, terms: impl Fn(&T) -> [f64; 3]) -> Vec<T> {
    let cmp = |a: &[f64; 3], b: &[f64; 3]| {
        b[0].total_cmp(&a[0])
            .then(b[1].total_cmp(&a[1]))
            .then(b[2].total_cmp(&a[2]))
    };
    items.sort_by(|a, b| cmp(&terms(a), &terms(b)));
    // d -> r, with r strictly decreasing as d increases.
    let mut stairs: BTreeMap<Key, f64> = BTreeMap::new();
    let mut keep = Vec::with_capacity(items.len());
    let mut i = 0;
    while i < items.len() {
        let t = terms(&items[i]);
        let group = items[i..]
            .iter()
            .take_while(|x| cmp(&terms(x), &t) == Ordering::Equal)
            .count();
        // Everything before the group differs from t and has c >= t.c; one with
        // d >= t.d and r >= t.r therefore dominates it.
        let dominated = stairs
            .range(Key(t[1])..)
            .next()
            .is_some_and(|(_, &r)| r >= t[2]);
        keep.extend(std::iter::repeat_n(!dominated, group));
        if !dominated {
            let lower: Vec<Key> = stairs
                .range(..=Key(t[1]))
                .rev()
                .take_while(|(_, &r)| r <= t[2])
                .map(|(k, _)| *k)
                .collect();
            for k in lower {
                stairs.remove(&k);
            }
            stairs.insert(Key(t[1]), t[2]);
        }
        i += group;
    }
    let mut flags = keep.into_iter();
    items.retain(|_| flags.next().unwrap_or(false));
    items
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn dominates(a: &[f64; 3], b: &[f64; 3]) -> bool {
        (0..3).all(|i| a[i] >= b[i]) && (0..3).any(|i| a[i] > b[i])
    }

    /// The definition, literally: O(N^2).
    fn brute(items: &[[f64; 3]]) -> Vec<[f64; 3]> {
        items
            .iter()
            .filter(|p| !items.iter().any(|q| dominates(q, p)))
            .copied()
            .collect()
    }

    fn sorted(mut v: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
        v.sort_by(|a, b| {
            a.iter()
                .zip(b)
                .fold(Ordering::Equal, |o, (x, y)| o.then(x.total_cmp(y)))
        });
        v
    }

    #[test]
    fn a_hand_made_set() {
        let pts = vec![
            [0.9, 0.1, 0.1], // best c
            [0.1, 0.9, 0.1], // best d
            [0.1, 0.1, 0.9], // best r
            [0.5, 0.5, 0.5], // balanced
            [0.4, 0.5, 0.5], // dominated by the balanced one
            [0.5, 0.5, 0.5], // a twin of the balanced one: kept too
            [0.1, 0.1, 0.1], // dominated by everything
        ];
        let f = front(pts, |p| *p);
        assert_eq!(
            f,
            vec![
                [0.9, 0.1, 0.1],
                [0.5, 0.5, 0.5],
                [0.5, 0.5, 0.5],
                [0.1, 0.9, 0.1],
                [0.1, 0.1, 0.9]
            ]
        );
    }

    proptest! {
        #[test]
        fn the_front_is_exactly_the_non_dominated_set(
            // Coarse values make ties and duplicates common.
            pts in prop::collection::vec(prop::array::uniform3(0u8..6), 0..120)
        ) {
            let pts: Vec<[f64; 3]> = pts.iter().map(|p| p.map(|v| v as f64 / 5.0)).collect();
            prop_assert_eq!(sorted(front(pts.clone(), |p| *p)), sorted(brute(&pts)));
        }

        #[test]
        fn the_best_configuration_for_any_weights_is_on_the_front(
            pts in prop::collection::vec(prop::array::uniform3(0.0f64..1.0), 1..200),
            w in prop::array::uniform3(0.0f64..1.0),
        ) {
            let score = |p: &[f64; 3]| w[0] * p[0] + w[1] * p[1] + w[2] * p[2];
            let best = pts.iter().map(score).fold(f64::NEG_INFINITY, f64::max);
            let f = front(pts.clone(), |p| *p);
            prop_assert!(f.iter().any(|p| score(p) == best));
        }

        #[test]
        fn fronts_of_parts_merge_into_the_front_of_the_whole(
            pts in prop::collection::vec(prop::array::uniform3(0u8..8), 0..150),
            cut in 0usize..150,
        ) {
            let pts: Vec<[f64; 3]> = pts.iter().map(|p| p.map(f64::from)).collect();
            let cut = cut.min(pts.len());
            let mut merged = front(pts[..cut].to_vec(), |p| *p);
            merged.extend(front(pts[cut..].to_vec(), |p| *p));
            prop_assert_eq!(sorted(front(merged, |p| *p)), sorted(front(pts, |p| *p)));
        }
    }
}
