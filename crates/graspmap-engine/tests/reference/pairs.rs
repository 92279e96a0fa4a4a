//! The two-arm sweep's fast path (`Sweep::fill`, which skips the rows that
//! cannot rank) against the straightforward one (`Sweep::fill_each`, every
//! assignment and branch combination scored and offered) on random
//! scenarios: random candidates (some out of reach, some repeated so that
//! whole rows tie exactly), weights (`c` alone makes `(a, b)` and `(b, a)`
//! and all their branch combinations tie), modes, branches, ranking lengths
//! (0, small, larger than the feasible rows) and chunkings; and with
//! enough candidates for the sample that seeds the chunks' floor. The counts and
//! the ranking must be the same, every score bit for bit.

use graspmap_engine::cooperate::{Partial, Row, Sweep};
use graspmap_engine::mag::ConfigSet;
use graspmap_engine::model::{
    Branch, Dexterity, LimitChecks, Normalization, Power, Weights, WeightsSpec,
};
use proptest::prelude::*;

use super::{scenario_at, Modes, POINTS};

/// A candidate: one of [`POINTS`] (the last is out of every arm's reach),
/// a point drawn in the object's box, or a repeat of an earlier candidate.
#[derive(Debug, Clone, Copy)]
enum Point {
    Listed(usize),
    Drawn(f64, f64),
    Repeat(usize),
}

fn point() -> impl Strategy<Value = Point> {
    prop_oneof![
        (0..POINTS.len()).prop_map(Point::Listed),
        (-0.44f64..0.31, -0.18f64..0.22).prop_map(|(x, y)| Point::Drawn(x, y)),
        (0usize..64).prop_map(Point::Repeat),
    ]
}

fn place(points: &[Point]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len());
    for p in points {
        let at = match *p {
            Point::Listed(i) => POINTS[i],
            Point::Drawn(x, y) => (x, y),
            Point::Repeat(i) if out.is_empty() => POINTS[i % POINTS.len()],
            Point::Repeat(i) => out[i % out.len()],
        };
        out.push(at);
    }
    out
}

const WEIGHTS: [(f64, f64, f64); 6] = [
    (1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0),
    (1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
    (0.0, 0.0, 1.0),
    (0.2, 0.5, 0.3),
    (0.0, 0.5, 0.5),
];

const BRANCHES: [&[Branch]; 3] = [
    &[Branch::Positive, Branch::Negative],
    &[Branch::Negative],
    &[Branch::Positive],
];

/// Rows as bits: keys and every score.
fn bits(rows: &[Row]) -> Vec<(u64, u32, [u64; 4])> {
    rows.iter()
        .map(|r| {
            let s = r.scores;
            (
                r.assignment,
                r.combo,
                [s.mag, s.c, s.d, s.r].map(f64::to_bits),
            )
        })
        .collect()
}

/// The fast path's counts and ranking against the straightforward one's,
/// whole and in chunks of `chunk` assignments.
fn same_as_every_row(
    points: &[Point],
    modes: Modes,
    branches: &[Branch],
    keep: usize,
    chunk: u64,
    arms: [usize; 2],
) -> Result<(), TestCaseError> {
    let sc = scenario_at(&modes, &place(points), branches, &[], LimitChecks::ALL);
    let sweep = Sweep::new(ConfigSet::new(&sc, &arms)).expect("small");
    let every = sweep.fill_each(0..sweep.assignments(), Partial::new(keep));
    let whole = sweep.fill(0..sweep.assignments(), Partial::new(keep));
    let merged = sweep
        .chunks(chunk)
        .map(|range| sweep.fill(range, Partial::new(keep)))
        .fold(Partial::new(keep), Partial::merge);
    for fast in [whole, merged] {
        prop_assert_eq!(fast.evaluated, every.evaluated);
        prop_assert_eq!(fast.feasible, every.feasible);
        prop_assert_eq!(
            bits(&fast.into_ranking()),
            bits(&every.clone().into_ranking())
        );
    }
    Ok(())
}

fn modes() -> impl Strategy<Value = Modes> {
    (
        0..WEIGHTS.len(),
        prop_oneof![Just(Normalization::Global), Just(Normalization::PerInstant)],
        prop_oneof![Just(Dexterity::Contact), Just(Dexterity::Grasp)],
        prop_oneof![Just(Power::Net), Just(Power::Absolute)],
    )
        .prop_map(|(w, normalization, dexterity, power)| {
            let (c, d, r) = WEIGHTS[w];
            Modes {
                normalization,
                dexterity,
                power,
                weights: Weights::new(WeightsSpec { c, d, r }).expect("valid weights"),
            }
        })
}

fn arms() -> impl Strategy<Value = [usize; 2]> {
    prop_oneof![Just([0usize, 1]), Just([1, 0]), Just([2, 0])]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn the_pair_path_that_skips_rows_ranks_and_counts_as_scoring_every_row(
        points in prop::collection::vec(point(), 2..40),
        modes in modes(),
        branches in 0..BRANCHES.len(),
        keep in prop_oneof![Just(0usize), 1usize..12, Just(10_000usize)],
        chunk in 1u64..200,
        arms in arms(),
    ) {
        same_as_every_row(&points, modes, BRANCHES[branches], keep, chunk, arms)?;
    }
}

proptest! {
    // Enough candidates for the sample that seeds every chunk's floor
    // (k ≥ 363), with chunks shorter and longer than a row.
    #![proptest_config(ProptestConfig::with_cases(6))]

    #[test]
    fn with_many_candidates_the_seeded_floor_ranks_as_scoring_every_row(
        points in prop::collection::vec(point(), 363..400),
        modes in modes(),
        branches in 0..BRANCHES.len(),
        keep in prop_oneof![1usize..12, Just(3_000usize), Just(5_000usize)],
        chunk in prop_oneof![1u64..400, 400u64..20_000],
        arms in arms(),
    ) {
        same_as_every_row(&points, modes, BRANCHES[branches], keep, chunk, arms)?;
    }
}
