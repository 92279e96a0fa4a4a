//! A valid job request into its units of work: the configurations it
//! scores and its chunks (ranges of the sweep's assignments, the lexicographic
//! lexicographic numbering), sized so that a chunk holds about the
//! configured number of configurations and a job has at most
//! [`MAX_CHUNKS`] of them.

use std::ops::Range;

use super::store::Kind;
use crate::service::job::{JobKind, JobWork};
use graspmap_engine::assignment;

/// The most chunks of one job: bounds the rows a submission inserts.
pub const MAX_CHUNKS: u64 = 10_000;

/// The stored kind of a wire kind.
pub fn kind(kind: JobKind) -> Kind {
    match kind {
        JobKind::Evaluate => Kind::Evaluate,
        JobKind::Pairs => Kind::Pairs,
        JobKind::Cooperate => Kind::Cooperate,
    }
}

/// The configurations `work` scores and its chunks. An `evaluate` job is
/// one chunk; a sweep with no assignment (more arms than candidates) is one
/// empty chunk, so that it too ends.
pub fn chunks(work: &JobWork, chunk_configurations: u64) -> (u64, Vec<Range<u64>>) {
    let k = work.scenario.candidates().len();
    let nb = work.scenario.settings().branches().len() as u64;
    match work.kind {
        JobKind::Evaluate => (k as u64 * nb, std::iter::once(0..1).collect()),
        JobKind::Pairs | JobKind::Cooperate => {
            let n = work.arms.len();
            // The cost check ran before: both fit in 64 bits.
            let assignments = assignment::count(k, n).unwrap_or(0);
            let combos = nb.saturating_pow(n as u32).max(1);
            if assignments == 0 {
                return (0, std::iter::once(0..0).collect());
            }
            let len = (chunk_configurations / combos)
                .max(assignments.div_ceil(MAX_CHUNKS))
                .max(1);
            let ranges = (0..assignments.div_ceil(len))
                .map(|i| i * len..((i + 1) * len).min(assignments))
                .collect();
            (assignments.saturating_mul(combos), ranges)
        }
    }
}
