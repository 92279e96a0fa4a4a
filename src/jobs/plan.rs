//! A valid job request into its units of work: the configurations it
//! scores and its chunks (ranges of the sweep's assignments, the lexicographic
//! lexicographic numbering), sized so that a chunk holds about the
//! configured number of configurations and a job has at most
//! [`MAX_CHUNKS`] of them.

use std::ops::Range;

use super::store::Kind;
use crate::service::job::{JobKind, JobTask};
use graspmap_engine::assignment;
use graspmap_engine::spatial::ik::MAX_SOLUTIONS;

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

/// The configurations `task` scores and its chunks. An `evaluate` job is
/// one chunk; a sweep with no assignment (more arms than candidates) is one
/// empty chunk, so that it too ends. A spatial task is counted with
/// [`MAX_SOLUTIONS`] (16) solutions per arm and candidate, the most there
/// can be, until a worker has run its IK and stores the actual count; its
/// chunks are ranges of assignments, known before the IK.
pub fn chunks(task: &JobTask, chunk_configurations: u64) -> (u64, Vec<Range<u64>>) {
    let (kind, k, n, per) = match task {
        JobTask::Planar(w) => (
            w.kind,
            w.scenario.candidates().len(),
            w.arms.len(),
            w.scenario.settings().branches().len() as u64,
        ),
        JobTask::Spatial(w) => (
            w.kind,
            w.scenario.candidates.len(),
            w.arms.len(),
            MAX_SOLUTIONS as u64,
        ),
    };
    match kind {
        JobKind::Evaluate => (k as u64 * per, std::iter::once(0..1).collect()),
        JobKind::Pairs | JobKind::Cooperate => {
            // The cost check ran before: both fit in 64 bits.
            let assignments = assignment::count(k, n).unwrap_or(0);
            let combos = per.saturating_pow(n as u32).max(1);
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
