//! Which arm configurations take part in a feasible configuration of a set,
//! and the largest grasp factor each can take part with (docs/model.md §3) — without
//! enumerating the `k!/(k−n)!` assignments; for planar contacts and, the
//! same way, for spatial ones (`D = 3`, the last section).
//!
//! The set has `n` arm slots and `k` candidates; `live(s, c)` says that
//! slot `s` holding candidate `c` is feasible on some branch. An assignment
//! σ (distinct candidates, one per slot) is feasible when `live(s, σ(s))`
//! for every slot, and (s, c) *takes part* when some feasible σ has
//! `σ(s) = c`. Only those enter the maxima `D_max`, `P_max`, and in the
//! `grasp` mode each with its largest factor over those σ,
//! `g*(s, c) = max 1/det(G Gᵀ)²`, i.e. `1/d*²` with `d*` the smallest
//! `det(G Gᵀ)` over the feasible σ through (s, c). The enumeration of every
//! σ costs as much as the sweep itself; this module gets the same answers
//! in about the cost of following the arm configurations.
//!
//! ## Taking part: a matching argument
//!
//! Feasible assignments are the matchings that cover every slot in the
//! bipartite graph of slots and candidates with an edge for each live pair.
//! By Hall's theorem there is one iff every set of slots has at least as
//! many live candidates; we find a maximum matching `M` by augmenting paths
//! (Kuhn's algorithm, O(n²k)). If `M` misses a slot, nothing takes part.
//! Otherwise (s, c) takes part iff `live(s, c)` and one of:
//! 1. `M(s) = c`;
//! 2. `c` is free in `M`: give `c` to `s`, which frees `M(s)`;
//! 3. `c = M(s')` for another slot `s'`, and in the directed graph with an
//!    arc `x → y` when `live(x, M(y))` (`x ≠ y`: `x` can take `y`'s
//!    candidate), `s'` reaches `s` (an alternating cycle: each slot on it
//!    takes the next one's candidate, the last takes `M(s)`), or reaches a
//!    slot with a live free candidate (an alternating path ending at it).
//!
//! These suffice: each builds a covering matching with `(s, c)`. They are
//! necessary: if `M'` covers every slot and holds `(s, c)`, `c ≠ M(s)` and
//! `c` is matched, follow from `s' = M⁻¹(c)` the edge of `M'` at `s'`, to
//! `M'(s')`, which is free in `M` (case 3, path) or `M(y)` for a slot `y`;
//! repeat from `y`. The slots visited are distinct (`M` and `M'` are
//! matchings), so the walk ends at a free candidate, or at `M(s)` — at `s`.
//! Reachability among the `n` slots is a closure over n² arcs, so the whole
//! test costs O(n²k + n³) once and O(1) per (s, c).
//!
//! ## The grasp factor: the nearest completions
//!
//! In the `contact` mode the factor is 1. In the `grasp` mode (grasp.rs,
//! Lagrange's identity) `det(G Gᵀ) = n (n² + S)` with the *spread*
//! `S = Σ_{i<j} |r_i − r_j|² = n Σ_i |r_i − r̄|²` of the offsets; so `d*` is
//! the completion of (s, c) of least spread. The spread grows as points are
//! added: with `Q` a set of `m` points, centroid `q̄` and `V = S(Q)/m`
//! (parallel axes), a further point `p` adds `Σ_{q∈Q} |p − q|² =
//! m |p − q̄|² + V`, and so a completion of `Q` by `ρ` more points has
//! `S ≥ S(Q) (1 + ρ/m)`. We search the completions depth first, one slot
//! after another, each slot's live candidates visited nearest to the current
//! centroid first ([`crate::nearest`]); as `S(Q ∪ {p})` grows with
//! `|p − q̄|`, a slot's loop stops at the first candidate whose bound
//! exceeds the best completion found (seeded with the one the matching
//! gives). Only completions near (s, c) are visited: for the usual
//! candidate sets (grids, points along an outline, random points) a handful
//! each, and in the worst case (many candidates at one distance) no more
//! than the enumeration of the completions of (s, c).
//!
//! **Why the factors are exactly the enumeration's.** The enumeration keeps
//! `max 1/(d·d)` over the computed `d = invariants(σ).gram_determinant`;
//! `x ↦ 1/(x·x)` is non-increasing in floating point too (rounding is
//! monotone), so that maximum is `1/(d_min·d_min)` with `d_min` the least
//! computed `d`. We take `d` from the same function on every completion we
//! visit, so we find `d_min` as long as we visit a completion attaining it.
//! We do: a branch is cut only when its bound exceeds the spread of the best
//! completion so far by relative (`RELATIVE_SLACK`) and absolute
//! margins far above the rounding of the bound and of `invariants` (about
//! 1e-14 relative); a completion whose computed `d` is at most the best's
//! has a true spread below that threshold, and so has every bound on its way.
//! The property test below checks both answers against the enumeration, bit
//! for bit.
//!
//! ## In space: the centroidal inertia of the contacts
//!
//! With spatial contacts (offsets `r_j` in three dimensions) the grasp is the
//! 6 × 6n `G` of [`crate::spatial::grasp`], and
//! `G Gᵀ = [[n I3, −[S]×], [[S]×, n I3 + Σ_j (|r_j|² I3 − r_j r_jᵀ)]]`,
//! `S = Σ_j r_j`. Its upper-left block is `n I3`, so by the Schur complement
//! `det(G Gᵀ) = n³ det(n I3 + P + [S]×²/n)` with `P = Σ_j (|r_j|² I3 − r_j r_jᵀ)`;
//! `[S]×² = S Sᵀ − |S|² I3` and `r̄ = S/n` make
//! `P + [S]×²/n = tr(Σ) I3 − Σ =: I_c`, where `Σ = Σ_j (r_j − r̄)(r_j − r̄)ᵀ` is
//! the contacts' scatter about their centroid (`I_c` is the inertia tensor of
//! unit masses at the contacts about their centroid). So
//! `det(G Gᵀ) = n³ det(n I3 + I_c)`: [`crate::spatial::grasp`] computes it so,
//! without cancellation (`n I3 + I_c ⪰ n I3`, so the determinant is at least
//! `n⁶`).
//!
//! The scatter grows as contacts are added: a contact `p` added to `m`
//! contacts with centroid `q̄` adds `m/(m+1) u uᵀ`, `u = p − q̄` (the parallel
//! axes again), so `I_c` grows by `m/(m+1) (|u|² I3 − u uᵀ) ⪰ 0` in the Loewner
//! order, and the determinant of `n I3 + I_c` with it (`n` is the final number
//! of contacts, fixed during a search). Hence every completion of a partial
//! set `Q` has `det(G Gᵀ) ≥ n³ det(A)`, `A = n I3 + I_c(Q)`: the bound
//! ([`Gram::floor`]) a branch is cut with. To stop a slot's loop in the
//! nearest-first order a bound that grows with `|u|` alone is needed
//! ([`Gram::reach`]): the increment `B = β (I3 − u uᵀ/|u|²)`, `β = m/(m+1) |u|²`,
//! has rank 2, and the two non-zero eigenvalues of `A^{-1/2} B A^{-1/2}` are
//! those of `β A⁻¹` compressed to the plane normal to `u`, so at least
//! `β / λmax(A)` (Rayleigh); with `λmax(A) ≤ n + tr(Σ)` (as `λmax(I_c) =
//! tr Σ − λmin(Σ)`), `det(A + B) ≥ det(A) (1 + β / (n + tr Σ))²`. At the first
//! level (one contact, `Σ = 0`) this bound is exact.
//!
//! The exactness argument is the plane's: the search takes the leaves'
//! determinants from the same function as the sweep, and cuts a branch only
//! when its bound exceeds the best leaf's computed determinant by
//! [`RELATIVE_SLACK`] (relative: the determinants are at least `n⁶ ≥ 1`, and
//! both the closed form and the bounds round at about 1e-15 relative).

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, Ordering};

use nalgebra::{Matrix3, SVector, Vector2, Vector3};

use crate::grasp::invariants;
use crate::model::Dexterity;
use crate::nearest::PointTree;
use crate::spatial::grasp::gram_determinant;
use crate::Error;

/// Search nodes between two polls of the stop flag.
const POLL_EVERY: u64 = 1 << 12;

/// A branch's bound must exceed the best completion's spread by this much,
/// relative to `n² + S`, before it is cut: a million times the rounding of
/// the bound and of `det(G Gᵀ)` (about 1e-14 relative for n ≤ 8). In space,
/// relative to the best determinant itself.
pub const RELATIVE_SLACK: f64 = 1e-8;

/// And by this much times `n² (1 + R²)`, `R` the largest offset: the
/// incremental bound's absolute rounding is about 1e-14 of that (planar).
const ABSOLUTE_SLACK: f64 = 1e-10;

/// The grasp's `det(G Gᵀ)` for contacts in `D` dimensions and how it grows
/// as contacts are added: what the nearest-completion search needs. The
/// bounds are in the search's own *key*, a non-decreasing function of the
/// determinant (the planar spread `S`, or the spatial determinant itself).
pub trait Gram<const D: usize> {
    /// What the search keeps of a partial set of contacts to bound its
    /// completions.
    type Spread: Copy;
    /// The spread of one contact, in a set that will hold `n`.
    fn single(n: f64) -> Self::Spread;
    /// The computed `det(G Gᵀ)` of contacts at `points` (the same bits in
    /// any order): the function the sweep takes its grasp factor from.
    fn determinant(points: &[SVector<f64, D>]) -> f64;
    /// The spread of `m` contacts of spread `s` and one more at `u` from
    /// their centroid (`d2 = |u|²`), in a set that will hold `n`.
    fn add(s: &Self::Spread, m: f64, u: &SVector<f64, D>, d2: f64, n: f64) -> Self::Spread;
    /// A lower bound, non-decreasing in `d2`, on the key of every
    /// completion (`rest` more contacts after it) of the `m` contacts of
    /// spread `s` and one more at squared distance `d2` from their centroid.
    fn reach(s: &Self::Spread, m: f64, d2: f64, n: f64, rest: f64) -> f64;
    /// A lower bound on the key of every completion (`rest` more contacts)
    /// of the `m` contacts of spread `s`.
    fn floor(s: &Self::Spread, m: f64, n: f64, rest: f64) -> f64;
    /// The largest bound that may still hold a completion whose computed
    /// determinant is at most `best`, `r2` the largest squared offset.
    fn threshold(best: f64, n: f64, r2: f64) -> f64;
}

/// The contacts' space: `Space<2>` the plane, `Space<3>` space.
#[derive(Debug, Clone, Copy)]
pub struct Space<const D: usize>;

impl Gram<2> for Space<2> {
    /// The spread `S = Σ_{i<j} |r_i − r_j|²`.
    type Spread = f64;

    fn single(_: f64) -> f64 {
        0.0
    }

    fn determinant(points: &[Vector2<f64>]) -> f64 {
        invariants(points).gram_determinant
    }

    fn add(s: &f64, m: f64, _: &Vector2<f64>, d2: f64, _: f64) -> f64 {
        // Σ_{q∈Q} |p − q|² = m |p − q̄|² + S(Q)/m.
        s + m * d2 + s / m
    }

    fn reach(s: &f64, m: f64, d2: f64, n: f64, rest: f64) -> f64 {
        // S(completion) >= S(Q') (1 + rest / |Q'|).
        Self::floor(&Self::add(s, m, &Vector2::zeros(), d2, n), m + 1.0, n, rest)
    }

    fn floor(s: &f64, m: f64, _: f64, rest: f64) -> f64 {
        s * (1.0 + rest / m)
    }

    fn threshold(best: f64, n: f64, r2: f64) -> f64 {
        // det = n (n² + S).
        let spread = best / n - n * n;
        spread + RELATIVE_SLACK * (n * n + spread.abs()) + ABSOLUTE_SLACK * n * n * (1.0 + r2)
    }
}

/// A partial set of spatial contacts: its scatter `Σ` about the centroid,
/// `tr Σ`, and `det(A)`, `A = n I3 + tr(Σ) I3 − Σ`.
#[derive(Debug, Clone, Copy)]
pub struct Scatter {
    scatter: Matrix3<f64>,
    trace: f64,
    det_a: f64,
}

impl Gram<3> for Space<3> {
    type Spread = Scatter;

    fn single(n: f64) -> Scatter {
        Scatter {
            scatter: Matrix3::zeros(),
            trace: 0.0,
            det_a: n * n * n,
        }
    }

    fn determinant(points: &[Vector3<f64>]) -> f64 {
        gram_determinant(points)
    }

    fn add(s: &Scatter, m: f64, u: &Vector3<f64>, d2: f64, n: f64) -> Scatter {
        let c = m / (m + 1.0);
        let scatter = s.scatter + u * u.transpose() * c;
        let trace = s.trace + c * d2;
        let a = Matrix3::identity() * (n + trace) - scatter;
        Scatter {
            scatter,
            trace,
            det_a: a.determinant(),
        }
    }

    fn reach(s: &Scatter, m: f64, d2: f64, n: f64, _: f64) -> f64 {
        let grow = 1.0 + (m / (m + 1.0)) * d2 / (n + s.trace);
        n * n * n * s.det_a * grow * grow
    }

    fn floor(s: &Scatter, _: f64, n: f64, _: f64) -> f64 {
        n * n * n * s.det_a
    }

    fn threshold(best: f64, _: f64, _: f64) -> f64 {
        best * (1.0 + RELATIVE_SLACK)
    }
}

/// The participation of a set's arm configurations: a covering matching and
/// the reachability among slots, and for the `grasp` mode one tree per slot
/// of its live candidates. Contacts are planar (`D = 2`) or spatial (`D = 3`).
#[derive(Debug)]
pub struct Participation<const D: usize = 2> {
    mode: Dexterity,
    n: usize,
    k: usize,
    /// `live[s * k + c]`.
    live: Vec<bool>,
    /// Candidate offsets (divided by the length scale).
    offsets: Vec<SVector<f64, D>>,
    /// `M(s)` for every slot, when `M` covers them all.
    matched: Option<Vec<usize>>,
    /// `M⁻¹(c)`.
    slot_of: Vec<Option<usize>>,
    /// `reach[x * n + y]`: slot `x` reaches slot `y` by at least one arc.
    reach: Vec<bool>,
    /// A live candidate free in `M`, per slot.
    free_of: Vec<Option<usize>>,
    /// Slot `x` reaches a slot with a live free candidate (itself included).
    reaches_free: Vec<bool>,
    /// The live candidates of each slot (`grasp` mode only).
    trees: Vec<PointTree<D>>,
    /// Candidates at the same point, live for the same slots, share a
    /// class (`grasp` mode only): the search tries one of them per choice.
    class: Vec<usize>,
}

impl<const D: usize> Participation<D>
where
    Space<D>: Gram<D>,
{
    /// The participation of `n` slots over the candidates at `offsets` with
    /// `live[s * k + c]` (`k = offsets.len()`).
    pub fn new(mode: Dexterity, n: usize, offsets: Vec<SVector<f64, D>>, live: Vec<bool>) -> Self {
        let k = offsets.len();
        assert_eq!(live.len(), n * k, "one flag per slot and candidate");
        let (matched, slot_of) = matching(n, k, &live);
        let mut out = Self {
            mode,
            n,
            k,
            live,
            offsets,
            matched: None,
            slot_of,
            reach: vec![false; n * n],
            free_of: vec![None; n],
            reaches_free: vec![false; n],
            trees: vec![],
            class: vec![],
        };
        let Some(m) = matched else {
            return out;
        };
        for x in 0..n {
            for y in (0..n).filter(|&y| y != x) {
                out.reach[x * n + y] = out.live[x * k + m[y]];
            }
            out.free_of[x] = (0..k).find(|&c| out.live[x * k + c] && out.slot_of[c].is_none());
        }
        // Transitive closure (Warshall).
        for via in 0..n {
            for x in 0..n {
                if out.reach[x * n + via] {
                    for y in 0..n {
                        out.reach[x * n + y] |= out.reach[via * n + y];
                    }
                }
            }
        }
        for x in 0..n {
            out.reaches_free[x] = out.free_of[x].is_some()
                || (0..n).any(|y| out.reach[x * n + y] && out.free_of[y].is_some());
        }
        if mode == Dexterity::Grasp {
            let mut classes: HashMap<(Vec<u64>, Vec<bool>), usize> = HashMap::new();
            out.class = (0..k)
                .map(|c| {
                    let p = out.offsets[c].iter().map(|v| v.to_bits()).collect();
                    let column = (0..n).map(|s| out.live[s * k + c]).collect();
                    let next = classes.len();
                    *classes.entry((p, column)).or_insert(next)
                })
                .collect();
            out.trees = (0..n)
                .map(|s| {
                    let live = (0..k).filter(|&c| out.live[s * k + c]);
                    PointTree::new(live.map(|c| (out.offsets[c], c)).collect())
                })
                .collect();
        }
        out.matched = Some(m);
        out
    }
    /// The number of slots `n` times candidates `k`: the (slot, candidate)
    /// pairs, numbered `s * k + c`.
    pub fn len(&self) -> usize {
        self.n * self.k
    }

    /// Whether there are no pairs.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether slot `s` holding candidate `c` takes part in a feasible
    /// assignment.
    pub fn takes_part(&self, s: usize, c: usize) -> bool {
        let Some(m) = &self.matched else {
            return false;
        };
        if !self.live[s * self.k + c] {
            return false;
        }
        match self.slot_of[c] {
            _ if m[s] == c => true,
            None => true,
            Some(other) => self.reaches_free[other] || self.reach[other * self.n + s],
        }
    }

    /// `None` when (s, c) takes no part, else its largest grasp factor: 1
    /// in the `contact` mode, `1/d*²` in the `grasp` mode. Polls `stop`.
    pub fn factor(&self, s: usize, c: usize, stop: &AtomicBool) -> Result<Option<f64>, Error> {
        if stop.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        if !self.takes_part(s, c) {
            return Ok(None);
        }
        match self.mode {
            Dexterity::Contact => Ok(Some(1.0)),
            Dexterity::Grasp => {
                let d = self.least_determinant(s, c, stop)?;
                Ok(Some(1.0 / (d * d)))
            }
        }
    }

    /// Every pair's [`Participation::factor`], on this thread.
    pub fn factors(&self, stop: &AtomicBool) -> Result<Vec<Option<f64>>, Error> {
        (0..self.len())
            .map(|i| self.factor(i / self.k, i % self.k, stop))
            .collect()
    }

    /// A feasible assignment with `σ(s) = c`, for (s, c) taking part: `M`
    /// changed along the alternating cycle or path that the module's
    /// documentation describes (found breadth first among the slots).
    fn completion(&self, s: usize, c: usize) -> Option<Vec<usize>> {
        let m = self.matched.as_ref()?;
        let mut sigma = m.clone();
        let Some(start) = self.slot_of[c].filter(|_| m[s] != c) else {
            sigma[s] = c;
            return Some(sigma);
        };
        let (n, k) = (self.n, self.k);
        let mut parent: Vec<Option<usize>> = vec![None; n];
        let mut seen = vec![false; n];
        seen[start] = true;
        let mut queue = VecDeque::from([start]);
        // The slot at which the walk ends, and the candidate it takes there:
        // the one `s` gives up (a cycle) or a free one (a path).
        let mut end = None;
        while let Some(x) = queue.pop_front() {
            if self.live[x * k + m[s]] {
                end = Some((x, m[s]));
                break;
            }
            if let Some(f) = self.free_of[x] {
                end = Some((x, f));
                break;
            }
            for y in 0..n {
                if y != s && !seen[y] && self.live[x * k + m[y]] {
                    seen[y] = true;
                    parent[y] = Some(x);
                    queue.push_back(y);
                }
            }
        }
        let (last, takes) = end?;
        // Along the walk start → … → last each slot takes its successor's
        // candidate; the last takes `takes`.
        sigma[s] = c;
        sigma[last] = takes;
        let mut y = last;
        while let Some(x) = parent[y] {
            sigma[x] = m[y];
            y = x;
        }
        Some(sigma)
    }

    /// The least computed `det(G Gᵀ)` over the feasible assignments with
    /// `σ(s) = c`, (s, c) taking part.
    fn least_determinant(&self, s: usize, c: usize, stop: &AtomicBool) -> Result<f64, Error> {
        // The matching's completion bounds the search from the start (it
        // exists for a pair taking part; without it the search is unbounded
        // until its first completion, still exact).
        let best = self.completion(s, c).map_or(f64::INFINITY, |sigma| {
            let points: Vec<SVector<f64, D>> = sigma.iter().map(|&j| self.offsets[j]).collect();
            Space::<D>::determinant(&points)
        });
        let r2 = self
            .offsets
            .iter()
            .map(|p| p.norm_squared())
            .fold(0.0, f64::max);
        let mut search = Search {
            part: self,
            others: (0..self.n).filter(|&x| x != s).collect(),
            chosen: vec![c],
            points: Vec::with_capacity(self.n),
            best,
            r2,
            nodes: 0,
            stop,
        };
        search.dfs(0, self.offsets[c], Space::<D>::single(self.n as f64))?;
        Ok(search.best)
    }
}

/// A maximum matching of slots to live candidates by augmenting paths:
/// `M(s)` for every slot when it covers them all, and `M⁻¹(c)`.
fn matching(n: usize, k: usize, live: &[bool]) -> (Option<Vec<usize>>, Vec<Option<usize>>) {
    fn augment(
        s: usize,
        k: usize,
        live: &[bool],
        seen: &mut [bool],
        slot_of: &mut [Option<usize>],
    ) -> bool {
        for c in 0..k {
            if live[s * k + c] && !seen[c] {
                seen[c] = true;
                let free = match slot_of[c] {
                    None => true,
                    Some(other) => augment(other, k, live, seen, slot_of),
                };
                if free {
                    slot_of[c] = Some(s);
                    return true;
                }
            }
        }
        false
    }
    let mut slot_of = vec![None; k];
    for s in 0..n {
        let mut seen = vec![false; k];
        if !augment(s, k, live, &mut seen, &mut slot_of) {
            return (None, slot_of);
        }
    }
    let mut m = vec![0; n];
    for (c, s) in slot_of.iter().enumerate() {
        if let Some(s) = s {
            m[*s] = c;
        }
    }
    (Some(m), slot_of)
}

/// The depth-first search for the least determinant completion of one (s, c).
struct Search<'a, const D: usize> {
    part: &'a Participation<D>,
    /// The slots to fill, in order.
    others: Vec<usize>,
    /// The candidates chosen so far, `c` first.
    chosen: Vec<usize>,
    /// Scratch for a leaf's offsets.
    points: Vec<SVector<f64, D>>,
    /// The least `det(G Gᵀ)` found.
    best: f64,
    /// The largest squared offset (for the planar absolute margin).
    r2: f64,
    nodes: u64,
    stop: &'a AtomicBool,
}

impl<const D: usize> Search<'_, D>
where
    Space<D>: Gram<D>,
{
    /// The largest bound on a branch's key that may still hold a
    /// completion as good as the best, with the margins.
    fn threshold(&self) -> f64 {
        Space::<D>::threshold(self.best, self.part.n as f64, self.r2)
    }

    /// Fills slot `others[level]` and on: `centroid` and `spread` are those
    /// of the `level + 1` points chosen.
    fn dfs(
        &mut self,
        level: usize,
        centroid: SVector<f64, D>,
        spread: <Space<D> as Gram<D>>::Spread,
    ) -> Result<(), Error> {
        self.nodes += 1;
        if self.nodes.is_multiple_of(POLL_EVERY) && self.stop.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        let part = self.part;
        if level == self.others.len() {
            // `chosen` is in the order c, others[0], ...; determinant() sorts.
            self.points.clear();
            self.points
                .extend(self.chosen.iter().map(|&j| part.offsets[j]));
            self.best = self.best.min(Space::<D>::determinant(&self.points));
            return Ok(());
        }
        let n = part.n as f64;
        let m = (level + 1) as f64;
        let rest = (self.others.len() - level - 1) as f64;
        let mut tried: Vec<usize> = Vec::new();
        for (cand, d2) in part.trees[self.others[level]].nearest_first(centroid) {
            // A candidate in the class of one tried here gives the same
            // point sets (swap the two in any completion).
            if self.chosen.contains(&cand) || tried.contains(&part.class[cand]) {
                continue;
            }
            tried.push(part.class[cand]);
            // The bound grows with d2: every candidate after this one is
            // cut too.
            if Space::<D>::reach(&spread, m, d2, n, rest) > self.threshold() {
                break;
            }
            let u = part.offsets[cand] - centroid;
            let child = Space::<D>::add(&spread, m, &u, d2, n);
            if Space::<D>::floor(&child, m + 1.0, n, rest) > self.threshold() {
                continue;
            }
            let next = (centroid * m + part.offsets[cand]) / (m + 1.0);
            self.chosen.push(cand);
            self.dfs(level + 1, next, child)?;
            self.chosen.pop();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::assignment;
    use proptest::prelude::*;

    /// The enumeration this module replaces, as it was: every assignment,
    /// feasible when each slot's candidate is live, its factor given to
    /// each of its (slot, candidate) pairs, the largest kept.
    fn enumerated<const D: usize>(
        mode: Dexterity,
        n: usize,
        offsets: &[SVector<f64, D>],
        live: &[bool],
    ) -> Vec<Option<f64>>
    where
        Space<D>: Gram<D>,
    {
        let k = offsets.len();
        let mut best: Vec<Option<f64>> = vec![None; n * k];
        let mut cands = vec![0usize; n];
        for idx in 0..assignment::count(k, n).expect("small") {
            assignment::decode(idx, k, &mut cands);
            if !(0..n).all(|s| live[s * k + cands[s]]) {
                continue;
            }
            let factor = match mode {
                Dexterity::Contact => 1.0,
                Dexterity::Grasp => {
                    let pts: Vec<SVector<f64, D>> = cands.iter().map(|&c| offsets[c]).collect();
                    let d = Space::<D>::determinant(&pts);
                    1.0 / (d * d)
                }
            };
            for (s, &c) in cands.iter().enumerate() {
                let e = &mut best[s * k + c];
                *e = Some(e.map_or(factor, |v: f64| v.max(factor)));
            }
        }
        best
    }

    fn case<const D: usize>() -> impl Strategy<Value = (usize, Vec<SVector<f64, D>>, Vec<bool>)> {
        (2usize..=4, 1usize..=9).prop_flat_map(|(n, k)| {
            let points = prop::collection::vec(
                prop_oneof![
                    // On a coarse grid: equal distances, coincident points.
                    prop::array::uniform::<_, D>(0i32..4)
                        .prop_map(|c| SVector::from(c.map(|x| f64::from(x) * 0.25))),
                    prop::array::uniform::<_, D>(-1.0f64..1.0).prop_map(SVector::from),
                ],
                k,
            );
            // Sparse to dense feasibility patterns.
            let density = 0.2f64..1.0;
            (
                Just(n),
                points,
                density,
                prop::collection::vec(0.0f64..1.0, n * k),
            )
                .prop_map(|(n, p, d, u)| (n, p, u.iter().map(|x| *x < d).collect::<Vec<bool>>()))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn participation_and_factors_equal_the_enumeration_bit_for_bit(
            (n, offsets, live) in case::<2>()
        ) {
            check_against_the_enumeration(n, &offsets, &live)?;
        }

        #[test]
        fn spatial_participation_and_factors_equal_the_enumeration_bit_for_bit(
            (n, offsets, live) in case::<3>()
        ) {
            check_against_the_enumeration(n, &offsets, &live)?;
        }
    }

    fn check_against_the_enumeration<const D: usize>(
        n: usize,
        offsets: &[SVector<f64, D>],
        live: &[bool],
    ) -> Result<(), TestCaseError>
    where
        Space<D>: Gram<D>,
    {
        let never = AtomicBool::new(false);
        for mode in [Dexterity::Contact, Dexterity::Grasp] {
            let expected = enumerated(mode, n, offsets, live);
            let part = Participation::new(mode, n, offsets.to_vec(), live.to_vec());
            let got = part.factors(&never).expect("not stopped");
            let bits =
                |v: &[Option<f64>]| v.iter().map(|x| x.map(f64::to_bits)).collect::<Vec<_>>();
            prop_assert_eq!(
                bits(&got),
                bits(&expected),
                "{:?} n {} live {:?}",
                mode,
                n,
                live
            );
            for (i, factor) in expected.iter().enumerate() {
                let (s, c) = (i / offsets.len(), i % offsets.len());
                prop_assert_eq!(part.takes_part(s, c), factor.is_some());
                if part.takes_part(s, c) {
                    let sigma = part.completion(s, c).expect("one exists");
                    prop_assert_eq!(sigma[s], c);
                    prop_assert!((0..n).all(|x| live[x * offsets.len() + sigma[x]]));
                    let mut distinct = sigma.clone();
                    distinct.sort_unstable();
                    distinct.dedup();
                    prop_assert_eq!(distinct.len(), n);
                }
            }
        }
        Ok(())
    }

    #[test]
    fn hall_fails_when_two_slots_share_one_candidate() {
        // Slots 0 and 1 can only take candidate 0; slot 2 anything.
        let live = [
            true, false, false, // slot 0
            true, false, false, // slot 1
            true, true, true, // slot 2
        ];
        let offsets = vec![Vector2::zeros(); 3];
        let part = Participation::new(Dexterity::Contact, 3, offsets, live.to_vec());
        assert!((0..9).all(|i| !part.takes_part(i / 3, i % 3)));
    }

    #[test]
    fn two_slots_take_their_nearest_live_partner_in_the_grasp_mode() {
        // det(G Gᵀ) = 8 + 2 |a - b|² for two contacts (grasp.rs).
        let offsets = vec![
            Vector2::new(0.0, 0.0),
            Vector2::new(0.3, 0.0),
            Vector2::new(0.0, 0.1),
            Vector2::new(1.0, 1.0),
        ];
        // Slot 1 cannot hold candidate 2, the nearest to candidate 0.
        let live = [
            true, true, true, true, // slot 0
            true, true, false, true, // slot 1
        ];
        let part = Participation::new(Dexterity::Grasp, 2, offsets, live.to_vec());
        let never = AtomicBool::new(false);
        let factor = part
            .factor(0, 0, &never)
            .expect("runs")
            .expect("takes part");
        let d: f64 = 8.0 + 2.0 * 0.09;
        assert!((factor - 1.0 / (d * d)).abs() < 1e-15);
        // Slot 0 at candidate 2: its nearest live partner for slot 1 is 0.
        let factor = part
            .factor(0, 2, &never)
            .expect("runs")
            .expect("takes part");
        let d: f64 = 8.0 + 2.0 * 0.01;
        assert!((factor - 1.0 / (d * d)).abs() < 1e-15);
        assert_eq!(part.factor(1, 2, &never), Ok(None));
    }

    #[test]
    fn two_spatial_slots_take_their_nearest_live_partner_in_the_grasp_mode() {
        // Two contacts a distance d apart: I_c = (|u|² I3 − u uᵀ)/2, so
        // det(G Gᵀ) = 2³ · 2 (2 + d²/2)² = 4 (4 + d²)².
        let offsets = vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.0, 0.0, 0.3),
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 1.0),
        ];
        let live = [
            true, true, true, true, // slot 0
            true, true, false, true, // slot 1
        ];
        let part = Participation::new(Dexterity::Grasp, 2, offsets, live.to_vec());
        let never = AtomicBool::new(false);
        let det = |d2: f64| 4.0 * (4.0 + d2) * (4.0 + d2);
        let factor = part
            .factor(0, 0, &never)
            .expect("runs")
            .expect("takes part");
        assert!((factor * det(0.09).powi(2) - 1.0).abs() < 1e-14);
        let factor = part
            .factor(0, 2, &never)
            .expect("runs")
            .expect("takes part");
        assert!((factor * det(0.01).powi(2) - 1.0).abs() < 1e-14);
        assert_eq!(part.factor(1, 2, &never), Ok(None));
    }

    #[test]
    fn a_raised_stop_flag_stops_a_long_search() {
        // Candidate 0 at the centre of 400 on a circle: every first choice
        // is at the same distance, so none is cut and the search is long.
        let k = 401;
        let offsets: Vec<Vector2<f64>> = (0..k)
            .map(|i| match i {
                0 => Vector2::zeros(),
                _ => {
                    let a = i as f64 * std::f64::consts::TAU / 400.0;
                    Vector2::new(a.cos(), a.sin()) * 0.3
                }
            })
            .collect();
        let part = Participation::new(Dexterity::Grasp, 4, offsets, vec![true; 4 * k]);
        let never = AtomicBool::new(false);
        let stop = AtomicBool::new(true);
        assert!(part.least_determinant(0, 0, &never).is_ok());
        assert_eq!(part.least_determinant(0, 0, &stop), Err(Error::Cancelled));
    }
}
