//! n cooperating spatial arms: every assignment of distinct candidates to
//! the arm slots × every combination of their listed solutions, scored and
//! ranked (docs/model.md §3 with solutions where the plane has branches).
//!
//! The sweep is factorised as the planar one ([`crate::cooperate`]): each
//! arm configuration was followed once ([`super::set`]); an assignment
//! costs one grasp (`C` and `det(G Gᵀ)`, a 6 × 6 eigen-decomposition, one
//! per distinct attitude in the Euler reading) and each of its feasible
//! solution combinations O(n). Assignments are numbered in lexicographic
//! order ([`crate::assignment`]) and swept in chunks whose
//! [`Partial`] results merge associatively (counts, top-K lists with the model
//! §3's tie rule, Pareto fronts), so one thread, many threads and many
//! machines give the same rows.
//!
//! **Rows.** A [`Row`]'s `assignment` is the assignment's number and its
//! `combo` the solutions' *positions* (indices into
//! [`SpatialSet::listed`]) in mixed radix, slot 0 most significant, each
//! slot's radix the most solutions it lists at any candidate. Positions are
//! in number order, so the ranking's tie order (candidate indices, then
//! solution numbers, arm A's first) is the order of `(assignment, combo)`.
//!
//! **Counts.** `evaluated` is `Σ_σ Π_i l_i(σ(i))` over the assignments σ,
//! `l_i(c)` the number of solutions slot `i` lists at candidate `c`; a chunk
//! adds its assignments' products, and [`SpatialSweep::evaluated`] gives the
//! whole sum at once, without sweeping, by a dynamic programme over the
//! candidates and the sets of slots already given one: O(k n 2ⁿ).
//!
//! **For the job layer.** Chunk ranges are ranges of assignment numbers
//! (`0..assignments()`, known from `k` and `n` alone, before any IK), so a
//! job can be cut into chunks at submission. Its exact total is known once
//! a worker has prepared the set ([`SpatialSweep::evaluated`]); until then
//! an upper bound is `assignments × 16ⁿ` (at most 16 solutions per arm and
//! candidate), and every chunk's [`Partial::evaluated`] is exact, so the
//! merged count is exact whatever the bound said. A worker prepares the set
//! once and then runs as many chunks as it claims: the IK and the tracking
//! run once per worker and job, never per chunk.

use std::ops::Range;

use super::set::SpatialSet;
use crate::assignment;
use crate::cooperate::{Chunked, Partial, Row};
use crate::track::Infeasible;
use crate::Error;

/// One slot's part of a row: the candidate and the listed solution's
/// position (an index into [`SpatialSet::listed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pick {
    /// The candidate's index in the set.
    pub candidate: usize,
    /// The solution's position among the slot's listed ones there.
    pub position: usize,
}

/// An infeasible arm configuration, listed once: a listed solution that
/// fails along the task, or a candidate with no listed solution at t0
/// (`position` is `None`; reason `unreachable` or `singular` at t0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfeasibleArm {
    /// The arm slot.
    pub slot: usize,
    /// The candidate's index in the set.
    pub candidate: usize,
    /// The listed solution's position (`None`: no solution listed).
    pub position: Option<usize>,
    /// The reason and the time (s).
    pub why: Infeasible,
}

/// The sweep over a normalised spatial set.
#[derive(Debug)]
pub struct SpatialSweep<'a> {
    set: SpatialSet<'a>,
    k: usize,
    assignments: u64,
    evaluated: u64,
    /// Per slot, the most solutions it lists at any candidate (at least 1).
    radix: Vec<u32>,
}

/// `Σ_σ Π_i count(i, σ(i))` over the assignments σ of distinct candidates
/// out of `k` to `n` slots: `dp[S]` sums, over the assignments of the slots
/// in `S` to distinct candidates seen so far, the products of their counts;
/// each candidate then goes to at most one slot not in `S`. Saturating
/// arithmetic gives `min(true, u128::MAX)`; `None` past `u64`.
fn weighted_assignments(n: usize, k: usize, count: impl Fn(usize, usize) -> u64) -> Option<u64> {
    let full = (1usize << n) - 1;
    let mut dp = vec![0u128; full + 1];
    dp[0] = 1;
    for c in 0..k {
        // Largest sets first, so that candidate c extends each set once.
        for set in (0..full).rev() {
            let here = dp[set];
            if here == 0 {
                continue;
            }
            for s in (0..n).filter(|s| set & (1 << s) == 0) {
                let add = here.saturating_mul(u128::from(count(s, c)));
                dp[set | 1 << s] = dp[set | 1 << s].saturating_add(add);
            }
        }
    }
    u64::try_from(dp[full]).ok()
}

impl<'a> SpatialSweep<'a> {
    /// The sweep of `set`; fails when the assignments or the configurations
    /// do not fit in 64 bits, or a row's solution combination in 32.
    pub fn new(set: SpatialSet<'a>) -> Result<Self, Error> {
        let (n, k) = (set.slots(), set.candidates());
        let assignments = assignment::count(k, n).ok_or(Error::TooLarge)?;
        // n! <= assignments < 2^64 (or none at all): n <= 20 below.
        let evaluated = if assignments == 0 {
            0
        } else {
            weighted_assignments(n, k, |s, c| set.listed(s, c).len() as u64)
                .ok_or(Error::TooLarge)?
        };
        let radix: Vec<u32> = (0..n)
            .map(|s| {
                let most = (0..k).map(|c| set.listed(s, c).len()).max().unwrap_or(0);
                most.max(1) as u32
            })
            .collect();
        radix
            .iter()
            .try_fold(1u32, |acc, &r| acc.checked_mul(r))
            .ok_or(Error::TooLarge)?;
        Ok(Self {
            set,
            k,
            assignments,
            evaluated,
            radix,
        })
    }

    /// The normalised set.
    pub fn set(&self) -> &SpatialSet<'a> {
        &self.set
    }

    /// The number of assignments: the sweep's index range is `0..assignments()`.
    pub fn assignments(&self) -> u64 {
        self.assignments
    }

    /// The number of configurations of the set (the `evaluated` of a whole
    /// sweep).
    pub fn evaluated(&self) -> u64 {
        self.evaluated
    }

    /// The chunks of `0..assignments()` with `len` assignments each (the
    /// last one shorter).
    pub fn chunks(&self, len: u64) -> impl Iterator<Item = Range<u64>> + use<'_> {
        assignment::ranges(self.assignments, len)
    }

    /// Each slot's candidate and listed solution in `row`.
    pub fn decode(&self, row: &Row) -> Vec<Pick> {
        let n = self.set.slots();
        let mut cands = vec![0; n];
        assignment::decode(row.assignment, self.k, &mut cands);
        let mut combo = row.combo;
        let mut positions = vec![0; n];
        for s in (0..n).rev() {
            positions[s] = (combo % self.radix[s]) as usize;
            combo /= self.radix[s];
        }
        cands
            .into_iter()
            .zip(positions)
            .map(|(candidate, position)| Pick {
                candidate,
                position,
            })
            .collect()
    }

    /// Scores the assignments in `range` (a sub-range of `0..assignments()`).
    pub fn chunk(&self, range: Range<u64>, keep: usize) -> Partial {
        self.fill(range, Partial::new(keep))
    }

    /// Scores the assignments in `range` into `out` (an empty result, e.g.
    /// one that keeps the Pareto front too).
    pub fn fill(&self, range: Range<u64>, mut out: Partial) -> Partial {
        let set = &self.set;
        let n = set.slots();
        if range.is_empty() {
            return out;
        }
        let mut cands = vec![0; n];
        let mut digits = vec![0usize; n];
        let mut positions = vec![0usize; n];
        assignment::decode(range.start, self.k, &mut cands);
        for idx in range.clone() {
            if idx > range.start {
                assignment::advance(self.k, &mut cands);
            }
            let lists: Vec<&[usize]> = (0..n).map(|s| set.feasible(s, cands[s])).collect();
            out.evaluated += (0..n)
                .map(|s| set.listed(s, cands[s]).len() as u64)
                .product::<u64>();
            if lists.iter().any(|l| l.is_empty()) {
                continue;
            }
            let grasp = set.grasp(&cands);
            digits.fill(0);
            'combos: loop {
                let mut combo = 0u32;
                for s in 0..n {
                    positions[s] = lists[s][digits[s]];
                    combo = combo * self.radix[s] + positions[s] as u32;
                }
                if let Ok(scores) = set.score(&cands, &positions, &grasp) {
                    out.push(Row {
                        scores,
                        assignment: idx,
                        combo,
                    });
                }
                // The next combination, the last slot fastest.
                let mut s = n;
                loop {
                    if s == 0 {
                        break 'combos;
                    }
                    s -= 1;
                    digits[s] += 1;
                    if digits[s] < lists[s].len() {
                        break;
                    }
                    digits[s] = 0;
                }
            }
        }
        out
    }

    /// Every infeasible arm configuration once, slot by slot, candidate by
    /// candidate, solution by solution.
    pub fn infeasible(&self) -> Vec<InfeasibleArm> {
        let set = &self.set;
        let mut out = vec![];
        for slot in 0..set.slots() {
            for candidate in 0..self.k {
                if let Some(why) = set.unlisted(slot, candidate) {
                    out.push(InfeasibleArm {
                        slot,
                        candidate,
                        position: None,
                        why,
                    });
                }
                for position in 0..set.listed(slot, candidate).len() {
                    if let Err(why) = set.terms(slot, candidate, position) {
                        out.push(InfeasibleArm {
                            slot,
                            candidate,
                            position: Some(position),
                            why: *why,
                        });
                    }
                }
            }
        }
        out
    }
}

impl Chunked for SpatialSweep<'_> {
    fn assignments(&self) -> u64 {
        self.assignments
    }

    fn configurations_per_assignment(&self) -> u64 {
        self.evaluated.div_ceil(self.assignments.max(1)).max(1)
    }

    fn fill(&self, range: Range<u64>, out: Partial) -> Partial {
        SpatialSweep::fill(self, range, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition: every assignment, the product of its counts.
    fn brute(n: usize, k: usize, count: &dyn Fn(usize, usize) -> u64) -> u64 {
        let mut out = vec![0; n];
        (0..assignment::count(k, n).expect("small"))
            .map(|i| {
                assignment::decode(i, k, &mut out);
                out.iter()
                    .enumerate()
                    .map(|(s, &c)| count(s, c))
                    .product::<u64>()
            })
            .sum()
    }

    #[test]
    fn the_weighted_count_of_assignments_is_the_sum_of_their_products() {
        // Unequal counts, some zero (a candidate out of reach for one slot).
        let counts = [[8, 0, 4, 2, 8], [3, 8, 0, 8, 1], [2, 2, 6, 0, 5]];
        for n in 1..=3 {
            for k in n..=5 {
                let count = |s: usize, c: usize| counts[s][c];
                assert_eq!(
                    weighted_assignments(n, k, count),
                    Some(brute(n, k, &count)),
                    "n {n} k {k}"
                );
            }
        }
        // By hand, two slots over three candidates: Σ_{a≠b} l0(a) l1(b)
        // = l0(0) (l1(1) + l1(2)) + l0(1) (l1(0) + l1(2)) + l0(2) (l1(0) + l1(1))
        // = 8 · 8 + 0 · 3 + 4 · 11.
        assert_eq!(weighted_assignments(2, 3, |s, c| counts[s][c]), Some(108));
        // Past 64 bits.
        assert_eq!(weighted_assignments(3, 1_000_000, |_, _| 16), None);
    }
}
