//! A job as the API shows it: status, progress, timestamps (RFC 3339, UTC),
//! the answer when done, large rankings paged; and the list of jobs.
//!
//! The stored answer is the synchronous answer's exact JSON text (a
//! ranking's page joined from its stored rows, each row's text kept as it
//! is), so a job's answer equals the synchronous one bit for bit. It is
//! written into the view's JSON as it is: never parsed again on the way
//! out.

use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use utoipa::ToSchema;

use crate::jobs::store::{JobRecord, Status};
use crate::jobs::wire_kind;
use crate::service::answer::{EvaluateResponse, RankingResponse};
use crate::service::job::JobKind;
use crate::service::spatial::answer::{SpatialEvaluateResponse, SpatialRankingResponse};
use graspmap_engine::compute::Prepared;

/// A job's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl From<Status> for JobStatus {
    fn from(status: Status) -> Self {
        match status {
            Status::Queued => JobStatus::Queued,
            Status::Running => JobStatus::Running,
            Status::Succeeded => JobStatus::Succeeded,
            Status::Failed => JobStatus::Failed,
            Status::Cancelled => JobStatus::Cancelled,
        }
    }
}

/// How far a job is.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Progress {
    /// Configurations scored by the completed chunks (monotone).
    pub done: u64,
    /// Configurations of the job (`evaluate`: candidates × branches). A
    /// spatial job is accepted with each arm counted with 16 solutions at
    /// each candidate (the most a 6-DOF arm has); once a worker has run its
    /// IK, the actual count.
    pub total: u64,
    /// Configurations per second since the job started; null before.
    pub rate: Option<f64>,
    /// Estimated seconds left at that rate; null when unknown, 0 when done.
    pub eta_seconds: Option<f64>,
    /// Present while the replica answering prepares the job (before it
    /// sweeps a chunk: following every arm configuration along the task,
    /// then settling which take part), absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub preparation: Option<Preparation>,
}

/// How far a job's preparation is, in steps: one per arm configuration
/// (arm × candidate × branch) followed, then one per (arm, candidate)
/// settled; for a spatial job one per (arm, candidate) whose IK solutions
/// are found and followed (the IK phase), then one per (arm, candidate)
/// settled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, ToSchema)]
pub struct Preparation {
    /// Steps done.
    pub done: u64,
    /// Steps in all.
    pub total: u64,
}

impl From<Prepared> for Preparation {
    fn from(step: Prepared) -> Self {
        Self {
            done: step.done,
            total: step.total,
        }
    }
}

/// Which rows of a ranking the answer holds.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Page {
    /// The first row shown (0-based).
    pub offset: u64,
    /// The most rows shown.
    pub limit: u64,
    /// Rows in the whole ranking.
    pub rows: u64,
}

/// A job's answer: that of `POST /v1/evaluate` or of `POST /v1/pairs`,
/// for a planar or a spatial scenario.
#[derive(Serialize, ToSchema)]
#[serde(untagged)]
pub enum JobResult {
    Evaluate(EvaluateResponse),
    Ranking(RankingResponse),
    SpatialEvaluate(SpatialEvaluateResponse),
    SpatialRanking(SpatialRankingResponse),
}

/// A job.
#[derive(Debug, Serialize, ToSchema)]
pub struct JobView {
    /// The job's id (a UUID); its URL is `/v1/jobs/{id}`.
    #[schema(value_type = uuid::Uuid)]
    pub id: String,
    pub kind: JobKind,
    pub status: JobStatus,
    pub progress: Progress,
    /// When it was accepted (RFC 3339, UTC).
    pub created_at: String,
    /// When a worker first claimed a chunk of it.
    pub started_at: Option<String>,
    /// When it ended.
    pub finished_at: Option<String>,
    /// When it and its result will be removed (its end plus the retention).
    pub expires_at: Option<String>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// The answer, once succeeded (a ranking paged by `offset` and `limit`).
    // Never set: `JobView::to_body` writes the stored text in its place.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<JobResult>)]
    pub result: Option<Box<RawValue>>,
    /// The rows of the ranking shown, for a ranking.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub page: Option<Page>,
}

/// A page of the jobs, newest first.
#[derive(Debug, Serialize, ToSchema)]
pub struct JobList {
    pub jobs: Vec<JobView>,
    /// Jobs matching the filter in all.
    pub total: u64,
    pub offset: u64,
    pub limit: u64,
}

impl JobView {
    /// The view of `job` at `now` (ms), results of `retention_ms`, without
    /// its result.
    pub fn new(job: &JobRecord, now: i64, retention_ms: i64) -> Self {
        let rate = job.started_at.and_then(|start| {
            let seconds = (job.finished_at.unwrap_or(now) - start) as f64 / 1e3;
            (seconds > 0.0 && job.done > 0).then(|| job.done as f64 / seconds)
        });
        let left = job.total.saturating_sub(job.done) as f64;
        let eta_seconds = if job.status.is_final() || left == 0.0 {
            Some(0.0)
        } else {
            rate.map(|r| left / r)
        };
        Self {
            id: job.id.to_string(),
            kind: wire_kind(job.kind),
            status: job.status.into(),
            progress: Progress {
                done: job.done,
                total: job.total,
                rate,
                eta_seconds,
                preparation: None,
            },
            created_at: rfc3339(job.created_at),
            started_at: job.started_at.map(rfc3339),
            finished_at: job.finished_at.map(rfc3339),
            expires_at: job
                .finished_at
                .map(|t| rfc3339(t.saturating_add(retention_ms))),
            error: job.error.clone(),
            result: None,
            page: None,
        }
    }

    /// Adds how far this replica is in preparing the job, if it is.
    pub fn with_preparation(mut self, step: Option<Prepared>) -> Self {
        self.progress.preparation = step.map(Preparation::from);
        self
    }

    /// The view's JSON with `answer` (JSON text, this service's own,
    /// written as it is) as its `result`, and `page` when it is a page of
    /// a ranking: the bytes serde would write for a view holding them.
    pub fn to_body(&self, answer: &str, page: Option<&Page>) -> Result<Vec<u8>, serde_json::Error> {
        debug_assert!(self.result.is_none() && self.page.is_none());
        let mut body = serde_json::to_vec(self)?;
        // The view's last fields, `result` and `page`, go before its `}`.
        body.pop();
        body.extend_from_slice(b",\"result\":");
        body.extend_from_slice(answer.as_bytes());
        if let Some(page) = page {
            body.extend_from_slice(b",\"page\":");
            serde_json::to_writer(&mut body, page)?;
        }
        body.push(b'}');
        Ok(body)
    }
}

/// `ms` since the Unix epoch as RFC 3339 in UTC, to the millisecond.
pub fn rfc3339(ms: i64) -> String {
    let (days, rest) = (ms.div_euclid(86_400_000), ms.rem_euclid(86_400_000));
    // Days to the civil date (H. Hinnant's algorithm, proleptic Gregorian).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    let (h, m, s, milli) = (
        rest / 3_600_000,
        rest / 60_000 % 60,
        rest / 1000 % 60,
        rest % 1000,
    );
    format!("{year:04}-{month:02}-{day:02}T{h:02}:{m:02}:{s:02}.{milli:03}Z")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_are_rfc3339_in_utc() {
        assert_eq!(rfc3339(0), "1970-01-01T00:00:00.000Z");
        // 2000-02-29 12:34:56.789, a leap day.
        assert_eq!(rfc3339(951_827_696_789), "2000-02-29T12:34:56.789Z");
        assert_eq!(rfc3339(-1), "1969-12-31T23:59:59.999Z");
    }

    #[test]
    fn a_body_is_what_serde_writes_for_the_view_holding_the_answer() {
        let job = JobRecord {
            id: uuid::Uuid::nil(),
            kind: crate::jobs::store::Kind::Pairs,
            status: Status::Succeeded,
            total: 10,
            done: 10,
            chunk_count: 1,
            error: None,
            created_at: 0,
            started_at: Some(1_000),
            finished_at: Some(2_000),
        };
        let answer = r#"{"ranking":[{"rank":2,"mag":0.30000000000000004}],"x":"\u00e9"}"#;
        let page = Page {
            offset: 1,
            limit: 1,
            rows: 7,
        };
        let view = JobView::new(&job, 5_000, 60_000);
        let body = view.to_body(answer, Some(&page)).expect("writes");
        let mut holding = JobView::new(&job, 5_000, 60_000);
        holding.result = Some(RawValue::from_string(answer.to_owned()).expect("JSON"));
        holding.page = Some(page);
        assert_eq!(body, serde_json::to_vec(&holding).expect("serialises"));
        let whole = view.to_body(answer, None).expect("writes");
        holding.page = None;
        assert_eq!(whole, serde_json::to_vec(&holding).expect("serialises"));
    }
}
