//! The two-arm sweep that skips what cannot rank (docs/model.md §4): the
//! same rows, scores and counts as scoring every assignment in turn
//! ([`super::Sweep::fill_each`]), with the work spent on the few
//! configurations that can reach the top K.
//!
//! A configuration's score is `mag = W1 c + W2 (g d_a + g d_b) / 2 +
//! W3 (r_a + r_b) / 2`: the grasp's `c` and factor `g` depend on the pair,
//! each arm's `d` and `r` on its own candidate and branch. So, in real
//! numbers and over the branch combinations of the ordered pair `(a, b)`,
//!
//! `mag ≤ W1 c(a, b) + share_0(a) + share_1(b) ≤ W1 ĉ(a) + share_0(a) + share_1(b)`
//!
//! with `share_i(x)` the largest `W2/2 · ĝ d + W3/2 · r` over slot `i`'s
//! feasible branches at candidate `x` and `ĝ ≥ g` (1 with `contact`; with
//! `grasp`, `g = 1 / det(G Gᵀ)²` and `det(G Gᵀ) = 2 (4 + |r_a − r_b|²) ≥ 8`,
//! so `ĝ = 1/64`; `d ≥ 0`). `ĉ(a)` bounds `C` times the weights' sum of
//! every pair holding `a`: with `h = (|r_a|² + |r_b|²)/2` and
//! `s = |r_a + r_b|`, `det2 = 4 + 4h − s²` and `λ+ ≥ 2 + 2h`
//! ([`crate::grasp`]), so `C² ≤ (4 + 4h) / (2 + 2h)² = 1 / (1 + h) ≤
//! 1 / (1 + |r_a|²/2)`.
//!
//! A chunk's rows (its first candidates) are taken by decreasing
//! `W1 ĉ(a) + share_0(a)`, each row's partners by decreasing `share_1(b)`:
//! once the bound of a partner falls below the result's floor (the K-th best
//! held, less twice the tie tolerance: nothing below it can rank, see
//! [`Partial::prune`]) so does every later one's, and the row stops. (The
//! short part of a row that a chunk starts or ends in, when there are many
//! candidates, checks its partners one by one in index order instead.) A
//! partner that passes has its grasp computed (in closed form,
//! [`pair_invariants`], the bits of the general form), the pair's bound
//! with its own `c` checked, and only then its branch combinations scored,
//! by the same calls as the straightforward path
//! ([`ConfigSet::grasp_terms`], [`ConfigSet::score_terms`]), so every score
//! has the same bits. The
//! result prunes as soon as it holds twice K rows, so that the floor rises
//! within the first row. The feasible count is each row's in closed form:
//! its feasible branches times the sum of its partners'.
//!
//! Every chunk's floor starts at the K-th best score of a sample of the
//! sweep's own configurations (the best candidates by bound with the best
//! partners by share, scored once per sweep), less twice the tie
//! tolerance: the sweep's K-th best is at least the sample's, so nothing
//! below can rank, in any chunk. So a chunk that holds one row, or part of
//! one (many candidates), skips as much as one that holds many; and the
//! floor, the same in every chunk and every chunking, keeps the merge
//! exact.
//!
//! The bounds are computed in another order than the scores, so each is
//! compared with a slack far above their rounding (see [`BOUND_SLACK`]). A
//! chunk's work stays bounded by its assignments (the pool polls the stop
//! flag between chunks, as for every sweep).

use std::ops::Range;

use nalgebra::Vector2;

use super::{Partial, Row, RANK_TIE};
use crate::grasp::pair_invariants;
use crate::mag::{grasp_factor, ConfigSet};

/// The slack on a bound, relative to the largest magnitude of the terms it
/// adds: a score and its bound each carry a few roundings of 2⁻⁵³ of that
/// magnitude (at most ten operations), about 1e-15; this is a thousand
/// times more, and far below any gap between scores that matters.
const BOUND_SLACK: f64 = 1e-12;

/// The smallest `det(G Gᵀ)` of two contacts, `2 (4 + |r_a − r_b|²) ≥ 8`
/// ([`crate::grasp`]): the largest grasp factor is the factor at it.
const PAIR_GRAM_MIN: f64 = 8.0;

/// A result prunes as soon as it holds this many rows more than twice the
/// ranking's length (so that its floor rises early; doubled after each
/// prune that keeps more, so ties cannot make pruning quadratic).
const EARLY_PRUNE: usize = 16;

/// A part of a row shorter than the partner list by this factor takes its
/// partners in index order: a chunk holds at most two such parts, and they
/// then cost their length, not the list's.
const SHORT_ROW: usize = 4;

/// The sample that seeds every chunk's floor: the configurations of the
/// first this many candidates of slot 0 by bound with the first this many
/// partners by share (at most `4 · 32²` configurations, scored once per
/// sweep: a ranking of up to about 4,000 rows starts every chunk at it).
const SAMPLE_SIDE: usize = 32;

/// The sample is drawn when the sweep has at least this many times its
/// pairs (`k ≥ 363`): in a smaller one its sort costs more than it saves.
const SAMPLE_WORTH: usize = 128;

/// What the two-arm path precomputes for a sweep: per slot and candidate,
/// the number of feasible branches and the largest share; slot 1's
/// candidates by share.
#[derive(Debug)]
pub(super) struct PairBounds {
    k: usize,
    /// Feasible branches of each candidate, per slot.
    feasible: [Vec<u64>; 2],
    /// `cumulative[b]`: slot 1's feasible branches of the candidates below `b`.
    cumulative: Vec<u64>,
    /// `share_i(x)` (module doc), per slot; `-inf` without a feasible branch.
    share: [Vec<f64>; 2],
    /// `W1 ĉ(a)` (module doc), per candidate.
    grasp_bound: Vec<f64>,
    /// Slot 1's candidates with a feasible branch, by decreasing share.
    partners: Vec<usize>,
    /// [`BOUND_SLACK`] times the largest magnitude of a score's terms.
    slack: f64,
    /// The scores of a sample of the sweep's feasible configurations
    /// ([`SAMPLE_SIDE`]), best first.
    sample: Vec<f64>,
}

impl PairBounds {
    /// The bounds of the two-slot set `set`.
    pub(super) fn new(set: &ConfigSet<'_>) -> Self {
        let sc = set.scenario;
        let k = sc.candidates.len();
        let w = sc.settings.weights;
        let g_max = grasp_factor(sc.settings.dexterity, PAIR_GRAM_MIN);
        let mut magnitude = 1.0 + set.weight_sum.abs();
        let mut feasible = [vec![0; k], vec![0; k]];
        let mut share = [vec![f64::NEG_INFINITY; k], vec![f64::NEG_INFINITY; k]];
        for slot in 0..2 {
            for cand in 0..k {
                for t in set.branch_terms(slot, cand).iter().flatten() {
                    let d = (g_max * t.dexterity).max(0.0);
                    feasible[slot][cand] += 1;
                    share[slot][cand] = share[slot][cand].max(0.5 * w.d * d + 0.5 * w.r * t.power);
                    magnitude = magnitude.max(2.0 * (d.abs() + t.power.abs()));
                }
            }
        }
        let cumulative = std::iter::once(0)
            .chain(feasible[1].iter().scan(0, |sum, &f| {
                *sum += f;
                Some(*sum)
            }))
            .collect();
        let grasp_bound: Vec<f64> = set
            .offsets
            .iter()
            .map(|r: &Vector2<f64>| w.c * set.weight_sum / (1.0 + 0.5 * r.norm_squared()).sqrt())
            .collect();
        let mut partners: Vec<usize> = (0..k).filter(|&b| feasible[1][b] > 0).collect();
        partners.sort_by(|&x, &y| share[1][y].total_cmp(&share[1][x]));
        let mut firsts: Vec<usize> = (0..k).filter(|&a| feasible[0][a] > 0).collect();
        let head = |a: usize| grasp_bound[a] + share[0][a];
        firsts.sort_by(|&x, &y| head(y).total_cmp(&head(x)));
        // Worth it only in a sweep far larger than the sample.
        let side = if k * k.saturating_sub(1) >= SAMPLE_WORTH * SAMPLE_SIDE * SAMPLE_SIDE {
            SAMPLE_SIDE
        } else {
            0
        };
        let mut sample: Vec<f64> = firsts
            .iter()
            .take(side)
            .flat_map(|&a| {
                partners
                    .iter()
                    .take(side)
                    .filter(move |&&b| b != a)
                    .map(move |&b| (a, b))
            })
            .flat_map(|(a, b)| {
                let grasp = set.grasp_terms(&pair_invariants(set.offsets[a], set.offsets[b]));
                let arm_b = set.branch_terms(1, b);
                set.branch_terms(0, a)
                    .iter()
                    .flat_map(move |ta| arm_b.iter().map(move |tb| (ta, tb)))
                    .filter_map(move |(ta, tb)| set.score_terms(&grasp, 2, [ta, tb]).ok())
            })
            .map(|scores| scores.mag)
            .collect();
        sample.sort_unstable_by(|x, y| y.total_cmp(x));
        Self {
            k,
            feasible,
            cumulative,
            share,
            grasp_bound,
            partners,
            slack: BOUND_SLACK * magnitude,
            sample,
        }
    }

    /// Scores the assignments in `range` (not empty) of `set` into `out`
    /// (which keeps no Pareto front), counting its feasible configurations.
    pub(super) fn fill(&self, set: &ConfigSet<'_>, range: Range<u64>, out: &mut Partial) {
        let rows = self.rows(range);
        for (a, partners) in &rows {
            out.feasible += self.feasible[0][*a] * self.partner_branches(*a, partners);
        }
        if out.keep == 0 {
            return;
        }
        // The sweep's K-th best is at least the sample's: nothing of the
        // sweep more than twice the tie tolerance below it can rank.
        if let Some(kth) = self.sample.get(out.keep - 1) {
            out.floor = out.floor.max(kth - 2.0 * RANK_TIE);
        }
        let head = |a: usize| self.grasp_bound[a] + self.share[0][a];
        let mut order: Vec<&(usize, Range<usize>)> = rows
            .iter()
            .filter(|(a, _)| self.feasible[0][*a] > 0)
            .collect();
        order.sort_by(|x, y| head(y.0).total_cmp(&head(x.0)));
        let mut limit = out.keep.saturating_mul(2).saturating_add(EARLY_PRUNE);
        for &(a, ref range) in order {
            let head = head(a);
            let below = |b: usize, out: &Partial| head + self.share[1][b] + self.slack < out.floor;
            if range.len() * SHORT_ROW < self.partners.len() {
                // A short part of a row: its partners in index order, each
                // checked (walking the whole list for them would cost k).
                for b in range.clone() {
                    if b != a && self.feasible[1][b] > 0 && !below(b, out) {
                        self.score_pair(set, (a, b), out, &mut limit);
                    }
                }
                continue;
            }
            for &b in &self.partners {
                if below(b, out) {
                    break; // and every later partner, whose share is smaller
                }
                if b != a && range.contains(&b) {
                    self.score_pair(set, (a, b), out, &mut limit);
                }
            }
        }
    }

    /// Offers the feasible configurations of the pair `(a, b)` unless the
    /// bound with its own `C` is below the floor; prunes `out` when it holds
    /// `limit` rows (then twice what it kept, if more). Inlined into both
    /// loops: called, it costs a fifth more instructions.
    #[inline(always)]
    fn score_pair(
        &self,
        set: &ConfigSet<'_>,
        (a, b): (usize, usize),
        out: &mut Partial,
        limit: &mut usize,
    ) {
        let grasp = set.grasp_terms(&pair_invariants(set.offsets[a], set.offsets[b]));
        let w_c = set.scenario.settings.weights.c;
        let bound = w_c * grasp.c + self.share[0][a] + self.share[1][b];
        if bound + self.slack < out.floor {
            return;
        }
        let nb = set.branches().len();
        let assignment = a as u64 * (self.k - 1) as u64 + (b - usize::from(b > a)) as u64;
        let arm_b = set.branch_terms(1, b);
        for (ba, ta) in set.branch_terms(0, a).iter().enumerate() {
            for (bb, tb) in arm_b.iter().enumerate() {
                let Ok(scores) = set.score_terms(&grasp, 2, [ta, tb]) else {
                    continue;
                };
                out.offer(Row {
                    scores,
                    assignment,
                    combo: (ba * nb + bb) as u32,
                });
                if out.rows.len() >= *limit {
                    out.prune();
                    *limit = (*limit).max(out.rows.len().saturating_mul(2));
                }
            }
        }
    }

    /// The rows of `range`: each first candidate `a` with the range of its
    /// partners `b` (candidates, `a` itself excluded) in `range`.
    fn rows(&self, range: Range<u64>) -> Vec<(usize, Range<usize>)> {
        let k1 = (self.k - 1) as u64;
        let (first, last) = (range.start / k1, (range.end - 1) / k1);
        (first..=last)
            .map(|a| {
                // Partner positions lo..hi, position j being candidate j + (j >= a).
                let lo = if a == first { range.start % k1 } else { 0 };
                let hi = if a == last {
                    (range.end - 1) % k1 + 1
                } else {
                    k1
                };
                let cand = |j: u64| (j + u64::from(j >= a)) as usize;
                (a as usize, cand(lo)..cand(hi - 1) + 1)
            })
            .collect()
    }

    /// Slot 1's feasible branches over the partners `b` in `partners` of `a`.
    fn partner_branches(&self, a: usize, partners: &Range<usize>) -> u64 {
        let all = self.cumulative[partners.end] - self.cumulative[partners.start];
        all - if partners.contains(&a) {
            self.feasible[1][a]
        } else {
            0
        }
    }
}
