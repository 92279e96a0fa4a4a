//! n cooperating arms (docs/model.md §4, pair ranking): every assignment of distinct
//! candidates to the arms × every branch combination, scored and ranked.
//!
//! The sweep is factorised: each arm configuration was followed once (cost
//! O(n k T) for k candidates and T samples, in [`super::mag`]), so a
//! configuration costs O(n) — `C` is constant along the task and the D and
//! power terms of an arm depend on its own candidate only. The assignments
//! are numbered in lexicographic order ([`super::assignment`]) and swept in
//! chunks whose [`Partial`] results merge associatively (top-K lists and
//! counts), so the same code serves one thread, many threads and many
//! machines.

mod pairs;

use std::ops::Range;

use self::pairs::PairBounds;
use super::assignment;
use super::mag::{ConfigSet, Scores};
use super::model::Branch;
use super::track::Infeasible;
use super::Error;

/// Scores within this of each other count as tied (docs/model.md §4).
pub const RANK_TIE: f64 = 1e-12;

/// A sweep over assignments that runs in chunks (the planar [`Sweep`] and
/// the spatial [`crate::spatial::sweep::SpatialSweep`]): what the CPU pool
/// and the job layer need of it.
pub trait Chunked: Sync {
    /// The sweep's index range is `0..assignments()`.
    fn assignments(&self) -> u64;
    /// Configurations per assignment (the mean, rounded up; at least 1):
    /// sizes the chunks.
    fn configurations_per_assignment(&self) -> u64;
    /// Scores the assignments in `range` into `out` (an empty result).
    fn fill(&self, range: Range<u64>, out: Partial) -> Partial;
}

/// One ranked configuration, compactly: its scores and its keys.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// The configuration's index and terms.
    pub scores: Scores,
    /// Lexicographic index of the assignment of candidates to the slots.
    pub assignment: u64,
    /// Index of the branch combination (slot 0 most significant, branches
    /// in canonical order).
    pub combo: u32,
}

/// A chunk's result: counts and the best rows. Merging is associative and
/// commutative; [`Partial::into_ranking`] gives the same list whatever the
/// chunking.
#[derive(Debug, Clone, PartialEq)]
pub struct Partial {
    /// Configurations evaluated.
    pub evaluated: u64,
    /// Of them, feasible.
    pub feasible: u64,
    keep: usize,
    /// No row below this can reach the top `keep` (the K-th best seen so
    /// far or, for two arms, of a sample of the sweep, less twice the tie
    /// tolerance: see [`Partial::prune`]).
    floor: f64,
    rows: Vec<Row>,
    /// When asked for: a superset of the Pareto front of the rows pushed
    /// (compressed to the front whenever it grows past `PARETO_SLACK`).
    pareto: Option<Vec<Row>>,
}

/// The Pareto buffer is reduced to its front when it reaches this length.
const PARETO_SLACK: usize = 1 << 16;

fn pareto_front(rows: Vec<Row>) -> Vec<Row> {
    super::pareto::front(rows, |r| [r.scores.c, r.scores.d, r.scores.r])
}

impl Partial {
    /// An empty result that keeps the best `keep` rows.
    pub fn new(keep: usize) -> Self {
        Self {
            evaluated: 0,
            feasible: 0,
            keep,
            floor: f64::NEG_INFINITY,
            rows: Vec::new(),
            pareto: None,
        }
    }

    /// An empty result that keeps the best `keep` rows and the Pareto front
    /// on `(c, d, r)` of every feasible row.
    pub fn with_pareto(keep: usize) -> Self {
        Self {
            pareto: Some(Vec::new()),
            ..Self::new(keep)
        }
    }

    /// An empty result that keeps what this one keeps.
    pub fn empty_like(&self) -> Self {
        Self {
            pareto: self.pareto.as_ref().map(|_| Vec::new()),
            ..Self::new(self.keep)
        }
    }

    /// A result from its parts, as [`Partial::keep`], [`Partial::floor`] and
    /// [`Partial::rows`] give them (for a store that persists chunk results).
    pub fn from_parts(
        evaluated: u64,
        feasible: u64,
        keep: usize,
        floor: f64,
        rows: Vec<Row>,
    ) -> Self {
        Self {
            evaluated,
            feasible,
            keep,
            floor,
            rows,
            pareto: None,
        }
    }

    /// How many rows the ranking keeps.
    pub fn keep(&self) -> usize {
        self.keep
    }

    /// No row below this can reach the ranking.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// The rows held, in no particular order.
    pub fn rows(&self) -> &[Row] {
        &self.rows
    }

    /// The same result with only the rows that can still rank (the smallest
    /// form to persist; merging it gives the same ranking).
    pub fn compact(mut self) -> Self {
        if self.keep > 0 && self.rows.len() > self.keep {
            self.prune();
        }
        self.pareto = self.pareto.map(pareto_front);
        self
    }

    /// The rows kept for the Pareto front (a superset of the front of the
    /// rows pushed), when it was asked for.
    pub fn pareto_rows(&self) -> Option<&[Row]> {
        self.pareto.as_deref()
    }

    /// The same result keeping `rows` for the Pareto front (for a store
    /// that persists chunk results; `None`: no front asked for).
    pub fn with_pareto_rows(self, rows: Option<Vec<Row>>) -> Self {
        Self {
            pareto: rows,
            ..self
        }
    }

    /// Offers a feasible row.
    #[inline]
    pub fn push(&mut self, row: Row) {
        self.feasible += 1;
        self.offer(row);
    }

    /// [`Partial::push`] of a row counted already.
    #[inline]
    fn offer(&mut self, row: Row) {
        // Most rows of a large sweep: below the floor, no front kept.
        if self.pareto.is_none() && (self.keep == 0 || row.scores.mag < self.floor) {
            return;
        }
        self.keep_row(row);
    }

    /// [`Partial::push`] past its counts: the front, then the top rows.
    fn keep_row(&mut self, row: Row) {
        if let Some(p) = &mut self.pareto {
            p.push(row);
            if p.len() >= PARETO_SLACK {
                *p = pareto_front(std::mem::take(p));
            }
        }
        if self.keep == 0 || row.scores.mag < self.floor {
            return;
        }
        self.rows.push(row);
        if self.rows.len() >= 2 * self.keep + 1024 {
            self.prune();
        }
    }

    /// The union of two results.
    pub fn merge(mut self, other: Partial) -> Partial {
        self.evaluated += other.evaluated;
        self.feasible += other.feasible;
        self.floor = self.floor.max(other.floor);
        self.pareto = match (self.pareto.take(), other.pareto) {
            (Some(mut a), Some(b)) => {
                a.extend(b);
                Some(if a.len() >= PARETO_SLACK {
                    pareto_front(a)
                } else {
                    a
                })
            }
            (a, b) => a.or(b),
        };
        self.rows.extend(other.rows);
        self.rows.retain(|r| r.scores.mag >= self.floor);
        if self.rows.len() > 2 * self.keep + 1024 {
            self.prune();
        }
        self
    }

    /// Drops the rows that cannot rank in the top `keep`. A row more than
    /// `2 RANK_TIE` below the K-th best cannot share a tie group with it
    /// (a group holds the rows within `RANK_TIE` of its first row), so it
    /// ranks below at least K rows.
    fn prune(&mut self) {
        let kth = self.keep - 1;
        self.rows
            .select_nth_unstable_by(kth, |a, b| b.scores.mag.total_cmp(&a.scores.mag));
        self.floor = self.floor.max(self.rows[kth].scores.mag - 2.0 * RANK_TIE);
        let floor = self.floor;
        self.rows.retain(|r| r.scores.mag >= floor);
    }

    /// The best `keep` rows in ranking order (docs/model.md §4): by `mag`
    /// descending; rows within `RANK_TIE` of a group's first row are tied and
    /// ordered by candidate indices (slot 0 first), then branches (positive
    /// first, slot 0 first).
    pub fn into_ranking(self) -> Vec<Row> {
        Self::rank(self.rows, self.keep)
    }

    /// The ranking (as [`Partial::into_ranking`]) and, when it was asked for,
    /// the Pareto front ordered the same way.
    pub fn into_ranking_and_front(self) -> (Vec<Row>, Option<Vec<Row>>) {
        let front = self.pareto.map(|p| {
            let f = pareto_front(p);
            let len = f.len();
            Self::rank(f, len)
        });
        (Self::rank(self.rows, self.keep), front)
    }

    fn rank(mut rows: Vec<Row>, keep: usize) -> Vec<Row> {
        let key = |r: &Row| (r.assignment, r.combo);
        rows.sort_by(|a, b| {
            b.scores
                .mag
                .total_cmp(&a.scores.mag)
                .then(key(a).cmp(&key(b)))
        });
        let mut i = 0;
        while i < rows.len() {
            let lead = rows[i].scores.mag;
            let end = i + rows[i..]
                .iter()
                .take_while(|r| lead - r.scores.mag <= RANK_TIE)
                .count();
            rows[i..end].sort_by_key(key);
            i = end;
        }
        rows.truncate(keep);
        rows
    }
}

/// An arm configuration that is infeasible, listed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InfeasibleArm {
    /// The arm's slot in the set.
    pub slot: usize,
    /// The candidate's index in the scenario.
    pub candidate: usize,
    /// The IK branch.
    pub branch: Branch,
    /// The reason and the first failing sample.
    pub why: Infeasible,
}

/// The sweep over a normalised set.
#[derive(Debug)]
pub struct Sweep<'s> {
    set: ConfigSet<'s>,
    k: usize,
    combos: u32,
    assignments: u64,
    /// A two-arm set's bounds (its fast path, [`pairs`]).
    pairs: Option<PairBounds>,
}

impl<'s> Sweep<'s> {
    /// The sweep of `set`; fails when the count overflows.
    pub fn new(set: ConfigSet<'s>) -> Result<Self, Error> {
        let k = set.scenario.candidates.len();
        let n = set.slots();
        let nb = set.branches().len() as u32;
        let combos = nb.checked_pow(n as u32).ok_or(Error::TooLarge)?;
        let assignments = assignment::count(k, n).ok_or(Error::TooLarge)?;
        assignments
            .checked_mul(u64::from(combos))
            .ok_or(Error::TooLarge)?;
        Ok(Self {
            pairs: (n == 2).then(|| PairBounds::new(&set)),
            set,
            k,
            combos,
            assignments,
        })
    }

    /// The normalised set.
    pub fn set(&self) -> &ConfigSet<'s> {
        &self.set
    }

    /// The number of assignments: the sweep's index range is `0..assignments()`.
    pub fn assignments(&self) -> u64 {
        self.assignments
    }

    /// The number of configurations: assignments × branch combinations.
    pub fn evaluated(&self) -> u64 {
        self.assignments * u64::from(self.combos)
    }

    /// Configurations per assignment.
    pub fn combos(&self) -> u32 {
        self.combos
    }

    /// Candidates (per slot) and branches (per slot) of a row.
    pub fn decode(&self, row: &Row) -> (Vec<usize>, Vec<Branch>) {
        let n = self.set.slots();
        let mut cands = vec![0; n];
        assignment::decode(row.assignment, self.k, &mut cands);
        (
            cands,
            self.branch_indices(row.combo)
                .into_iter()
                .map(|b| self.set.branches()[b])
                .collect(),
        )
    }

    fn branch_indices(&self, combo: u32) -> Vec<usize> {
        let nb = self.set.branches().len() as u32;
        let n = self.set.slots() as u32;
        (0..n)
            .map(|i| ((combo / nb.pow(n - 1 - i)) % nb) as usize)
            .collect()
    }

    /// Scores the assignments in `range` (a sub-range of `0..assignments()`).
    pub fn chunk(&self, range: Range<u64>, keep: usize) -> Partial {
        self.fill(range, Partial::new(keep))
    }

    /// Scores the assignments in `range` into `out` (an empty result, e.g.
    /// one that keeps the Pareto front too). Two arms without a front take
    /// the path that skips what cannot rank (by bounds on each row's
    /// scores); the same ranking, scores and counts as [`Sweep::fill_each`].
    pub fn fill(&self, range: Range<u64>, mut out: Partial) -> Partial {
        match &self.pairs {
            Some(bounds) if out.pareto.is_none() => {
                out.evaluated += (range.end - range.start) * u64::from(self.combos);
                if !range.is_empty() {
                    bounds.fill(&self.set, range, &mut out);
                }
                out
            }
            _ => self.fill_each(range, out),
        }
    }

    /// [`Sweep::fill`] the straightforward way, every assignment and branch
    /// combination in turn: the reference of the two-arm path.
    pub fn fill_each(&self, range: Range<u64>, mut out: Partial) -> Partial {
        let n = self.set.slots();
        let nb = self.set.branches().len();
        let mut cands = vec![0; n];
        let range_start = range.start;
        let combos: Vec<Vec<usize>> = (0..self.combos).map(|c| self.branch_indices(c)).collect();
        // Whether each (slot, candidate) is feasible on some branch.
        let live: Vec<bool> = (0..n * self.k)
            .map(|i| (0..nb).any(|b| self.set.arm_terms(i / self.k, i % self.k, b).is_ok()))
            .collect();
        out.evaluated += (range.end - range.start) * u64::from(self.combos);
        if range.is_empty() {
            return out;
        }
        assignment::decode(range.start, self.k, &mut cands);
        // Reused for every assignment: the candidates' offsets and each
        // slot's terms by branch.
        let mut offsets = Vec::with_capacity(n);
        let mut slots = Vec::with_capacity(n);
        for idx in range {
            if idx > range_start {
                assignment::advance(self.k, &mut cands);
            }
            if !cands.iter().enumerate().all(|(s, &c)| live[s * self.k + c]) {
                continue;
            }
            let grasp = self
                .set
                .grasp_terms(&self.set.grasp_with(&cands, &mut offsets));
            slots.clear();
            slots.extend(
                cands
                    .iter()
                    .enumerate()
                    .map(|(s, &c)| self.set.branch_terms(s, c)),
            );
            for (combo, branches) in combos.iter().enumerate() {
                let arms = branches.iter().zip(&slots).map(|(&b, terms)| &terms[b]);
                if let Ok(scores) = self.set.score_terms(&grasp, n, arms) {
                    out.push(Row {
                        scores,
                        assignment: idx,
                        combo: combo as u32,
                    });
                }
            }
        }
        out
    }

    /// The chunks of `0..assignments()` with `len` assignments each (the
    /// last one shorter).
    pub fn chunks(&self, len: u64) -> impl Iterator<Item = Range<u64>> + use<'_> {
        assignment::ranges(self.assignments, len)
    }

    /// Every infeasible arm configuration once, by slot, candidate, branch.
    pub fn infeasible(&self) -> Vec<InfeasibleArm> {
        let nb = self.set.branches().len();
        let mut out = vec![];
        for slot in 0..self.set.slots() {
            for candidate in 0..self.k {
                for b in 0..nb {
                    if let Err(why) = self.set.arm_terms(slot, candidate, b) {
                        out.push(InfeasibleArm {
                            slot,
                            candidate,
                            branch: self.set.branches()[b],
                            why: *why,
                        });
                    }
                }
            }
        }
        out
    }
}

impl Chunked for Sweep<'_> {
    fn assignments(&self) -> u64 {
        self.assignments
    }

    fn configurations_per_assignment(&self) -> u64 {
        u64::from(self.combos.max(1))
    }

    fn fill(&self, range: Range<u64>, out: Partial) -> Partial {
        Sweep::fill(self, range, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(mag: f64, assignment: u64, combo: u32) -> Row {
        Row {
            scores: Scores {
                mag,
                c: 0.0,
                d: 0.0,
                r: 0.0,
            },
            assignment,
            combo,
        }
    }

    #[test]
    fn the_pareto_front_survives_any_chunking_and_equals_the_front_of_all_rows() {
        let rows: Vec<Row> = (0..3000u64)
            .map(|i| {
                let (c, d, r) = ((i * 7) % 11, (i * 13) % 17, (i * 29) % 23);
                let s = Scores {
                    mag: (c + d + r) as f64,
                    c: c as f64,
                    d: d as f64,
                    r: r as f64,
                };
                Row {
                    scores: s,
                    assignment: i,
                    combo: 0,
                }
            })
            .collect();
        let dominated = |a: &Row| rows.iter().any(|b| dominates(b, a));
        let mut brute: Vec<u64> = rows
            .iter()
            .filter(|r| !dominated(r))
            .map(|r| r.assignment)
            .collect();
        brute.sort();
        assert!(!brute.is_empty());
        for split in [1usize, 7, 3000] {
            let merged = rows
                .chunks(split)
                .map(|c| {
                    let mut p = Partial::with_pareto(3);
                    c.iter().for_each(|r| p.push(*r));
                    p
                })
                .fold(Partial::with_pareto(3), Partial::merge);
            let (top, front) = merged.into_ranking_and_front();
            assert_eq!(top.len(), 3);
            let mut got: Vec<u64> = front
                .expect("asked for")
                .iter()
                .map(|r| r.assignment)
                .collect();
            got.sort();
            assert_eq!(got, brute, "split {split}");
        }
        assert_eq!(Partial::new(3).into_ranking_and_front().1, None);
    }

    /// `b` dominates `a`: at least as good on `c`, `d` and `r`, better on one.
    fn dominates(b: &Row, a: &Row) -> bool {
        let (x, y) = (
            [b.scores.c, b.scores.d, b.scores.r],
            [a.scores.c, a.scores.d, a.scores.r],
        );
        (0..3).all(|i| x[i] >= y[i]) && (0..3).any(|i| x[i] > y[i])
    }

    #[test]
    fn the_pareto_front_is_exact_across_compactions_at_the_slack() {
        // 2 × PARETO_SLACK + 1,234 rows: 1,000 on the plane c + d + r = 1 (no
        // two of them comparable: one at least as good on all three terms
        // would have the larger sum), the rest each a point of the plane
        // scaled by a factor in [0.3, 0.9) (dominated by that point), all
        // shuffled together. Pushing them compacts the buffer twice; the
        // merge of two halves compacts again.
        let mut seed = 7u64;
        let mut uniform = || {
            seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = seed;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let on_plane = 1000;
        let n = 2 * PARETO_SLACK + 1234;
        let mut terms: Vec<[f64; 3]> = (0..on_plane)
            .map(|_| {
                let c = 0.01 + 0.98 * uniform();
                let d = 0.01 + (0.98 - (c - 0.01)) * uniform();
                [c, d, 1.0 - c - d]
            })
            .collect();
        for i in on_plane..n {
            let p = terms[i % on_plane];
            let s = 0.3 + 0.6 * uniform();
            terms.push([s * p[0], s * p[1], s * p[2]]);
        }
        for i in (1..n).rev() {
            let j = (uniform() * (i + 1) as f64) as usize;
            terms.swap(i, j);
        }
        let rows: Vec<Row> = terms
            .iter()
            .enumerate()
            .map(|(i, &[c, d, r])| Row {
                scores: Scores {
                    mag: (c + d + r) / 3.0,
                    c,
                    d,
                    r,
                },
                assignment: i as u64,
                combo: 0,
            })
            .collect();
        // The expected front: every row that no other row dominates.
        let mut brute: Vec<u64> = rows
            .iter()
            .filter(|a| !rows.iter().any(|b| dominates(b, a)))
            .map(|r| r.assignment)
            .collect();
        brute.sort_unstable();
        assert_eq!(brute.len(), on_plane, "the plane's points, and only they");
        let same = |front: Option<Vec<Row>>, what: &str| {
            let mut ids: Vec<u64> = front
                .expect("asked for")
                .iter()
                .map(|r| r.assignment)
                .collect();
            ids.sort_unstable();
            let wrong = ids
                .iter()
                .filter(|i| brute.binary_search(i).is_err())
                .count();
            assert!(
                ids == brute,
                "{what}: {} rows on the front, {wrong} of them dominated; {} expected",
                ids.len(),
                brute.len()
            );
        };
        // One result fed every row: its buffer was compacted on the way.
        let mut whole = Partial::with_pareto(5);
        rows.iter().for_each(|r| whole.push(*r));
        let held = whole.pareto_rows().expect("asked for").len();
        assert!(held < PARETO_SLACK, "{held} rows held of {n} pushed");
        same(whole.into_ranking_and_front().1, "pushed");
        // Two halves, each below the slack after its own compactions,
        // merged past it.
        let (a, b) = rows.split_at(PARETO_SLACK / 2 + 1000);
        let fill = |part: &[Row]| {
            let mut p = Partial::with_pareto(5);
            part.iter().for_each(|r| p.push(*r));
            p
        };
        let (a, b) = (fill(a), fill(b));
        let held = |p: &Partial| p.pareto_rows().expect("asked for").len();
        assert!(
            held(&a) + held(&b) >= PARETO_SLACK,
            "the merge crosses the slack"
        );
        let merged = a.merge(b);
        assert!(held(&merged) < PARETO_SLACK, "the merge compacted");
        same(merged.into_ranking_and_front().1, "merged");
    }

    #[test]
    fn ties_within_the_tolerance_go_by_candidates_then_branches() {
        let mut p = Partial::new(10);
        // The group led by 0.8 + 0.5e-12 holds the rows down to 0.8 - 0.5e-12;
        // the row at 0.8 - 0.9e-12 leads the next group.
        let rows = [
            row(0.5, 9, 0),
            row(0.8, 7, 1),
            row(0.8 + 0.5e-12, 7, 0),
            row(0.8 - 0.4e-12, 3, 2),
            row(0.8 - 0.9e-12, 2, 0),
            row(0.7, 1, 0),
        ];
        for r in rows {
            p.push(r);
        }
        let keys: Vec<(u64, u32)> = p
            .into_ranking()
            .iter()
            .map(|r| (r.assignment, r.combo))
            .collect();
        assert_eq!(keys, vec![(3, 2), (7, 0), (7, 1), (2, 0), (1, 0), (9, 0)]);
    }

    #[test]
    fn pruning_keeps_exactly_the_top_rows_in_any_chunking() {
        // 5000 rows with many near-ties; the top 7 of the whole equal the top 7
        // of any split, merged in any order.
        let rows: Vec<Row> = (0..5000u64)
            .map(|i| {
                row(
                    ((i * 7919) % 613) as f64 * 1e-3 + ((i % 3) as f64) * 0.4e-12,
                    i,
                    (i % 4) as u32,
                )
            })
            .collect();
        let mut whole = Partial::new(7);
        rows.iter().for_each(|r| whole.push(*r));
        let expected = whole.into_ranking();
        // Brute force: sort everything, then apply the group rule.
        let mut brute = Partial::new(usize::MAX / 4);
        rows.iter().for_each(|r| brute.push(*r));
        let mut brute = brute.into_ranking();
        brute.truncate(7);
        assert_eq!(expected, brute);
        for split in [1usize, 13, 999, 2500] {
            let parts: Vec<Partial> = rows
                .chunks(split)
                .map(|c| {
                    let mut p = Partial::new(7);
                    c.iter().for_each(|r| p.push(*r));
                    p
                })
                .collect();
            let merged = parts
                .into_iter()
                .rev()
                .fold(Partial::new(7), Partial::merge);
            assert_eq!(merged.feasible, 5000);
            assert_eq!(merged.into_ranking(), expected, "split {split}");
        }
    }
}
