//! The table of the service's configurable limits: the one place that
//! names each limit's flag, environment variable, default, accepted range,
//! unit and the answer one past it. The command line's flags are declared
//! from these rows (`src/cli.rs`), the layers' defaults are the values the
//! rows take ([`Limits::DEFAULT`], [`JobSettings::DEFAULT`] and the HTTP
//! layer's own), and the documentation's limits table is [`markdown`] of
//! them, checked by a test.

use std::fmt::Write as _;

use clap::builder::RangedU64ValueParser;

use crate::jobs::JobSettings;
use crate::service::scenario::Limits;

/// What a limit counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// A number of things (candidates, samples, requests, …).
    Count,
    /// Bytes.
    Bytes,
    /// Seconds.
    Seconds,
}

/// One configurable limit: a row of the limits table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limit {
    /// What is limited, as the table says it.
    pub what: &'static str,
    /// The flag of `graspmap serve`, without its dashes (`body-limit`).
    pub flag: &'static str,
    /// The environment variable that sets it too.
    pub variable: &'static str,
    /// The value when neither is given.
    pub default: u64,
    /// The least value accepted at start-up.
    pub min: u64,
    /// The greatest value accepted at start-up.
    pub max: u64,
    /// What the numbers count.
    pub unit: Unit,
    /// A note on the default (what it amounts to), or empty.
    pub note: &'static str,
    /// What the service answers one past the limit.
    pub past: &'static str,
}

impl Limit {
    /// The clap parser that accepts `min..=max` only (anything else stops
    /// start-up with the flag, the value and the range).
    pub fn parser<T>(&self) -> RangedU64ValueParser<T>
    where
        T: TryFrom<u64> + Clone + Send + Sync + 'static,
        <T as TryFrom<u64>>::Error: std::error::Error + Send + Sync + 'static,
    {
        RangedU64ValueParser::<T>::new().range(self.min..=self.max)
    }

    /// The default as the type the setting is kept in.
    pub fn default_as<T: TryFrom<u64>>(&self) -> T {
        T::try_from(self.default)
            .unwrap_or_else(|_| panic!("the default of --{} fits its type", self.flag))
    }
}

const MIB: u64 = 1024 * 1024;
const DAY: u64 = 24 * 3600;
const YEAR: u64 = 365 * DAY;

/// The request body.
pub const BODY_BYTES: Limit = Limit {
    what: "request body",
    flag: "body-limit",
    variable: "GRASPMAP_BODY_LIMIT",
    default: 2 * MIB,
    min: 1_024,
    max: 1 << 30,
    unit: Unit::Bytes,
    note: "",
    past: "413 `body-too-large`, pointer `\"\"`",
};

/// Candidates of a scenario.
pub const CANDIDATES: Limit = Limit {
    what: "candidates, listed or generated",
    flag: "max-candidates",
    variable: "GRASPMAP_MAX_CANDIDATES",
    default: Limits::DEFAULT.max_candidates as u64,
    min: 1,
    max: 1_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/candidates`",
};

/// Trajectory samples.
pub const SAMPLES: Limit = Limit {
    what: "trajectory samples",
    flag: "max-samples",
    variable: "GRASPMAP_MAX_SAMPLES",
    default: Limits::DEFAULT.max_samples as u64,
    min: 2,
    max: 10_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/trajectory/samples`",
};

/// Manipulators.
pub const ARMS: Limit = Limit {
    what: "manipulators",
    flag: "max-arms",
    variable: "GRASPMAP_MAX_ARMS",
    default: Limits::DEFAULT.max_arms as u64,
    min: 1,
    max: 64,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/manipulators`",
};

/// Vertices of the outline and its holes.
pub const OUTLINE_VERTICES: Limit = Limit {
    what: "outline and hole vertices together",
    flag: "max-outline-vertices",
    variable: "GRASPMAP_MAX_OUTLINE_VERTICES",
    default: Limits::DEFAULT.max_outline_vertices as u64,
    min: 3,
    max: 100_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/object/outline` (at `/object/holes` when the outline \
           alone fits)",
};

/// Time series of one evaluation.
pub const SERIES: Limit = Limit {
    what: "time series of one evaluation (`series`)",
    flag: "max-series",
    variable: "GRASPMAP_MAX_SERIES",
    default: Limits::DEFAULT.max_series as u64,
    min: 1,
    max: 1_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/series`",
};

/// Samples of the time series of one evaluation together.
pub const SERIES_SAMPLES: Limit = Limit {
    what: "samples of an evaluation's time series together, counted as planar samples of 17 \
           numbers, about 330 bytes of the answer each (`series` × trajectory samples × the \
           numbers of a sample ÷ 17: a spatial sample is 29 numbers, 29/17 of a planar one)",
    flag: "max-series-samples",
    variable: "GRASPMAP_MAX_SERIES_SAMPLES",
    default: 100_001,
    min: 2,
    max: 100_000_000,
    unit: Unit::Count,
    note: "one series of the longest trajectory: about 33 MB of JSON",
    past: "422 `invalid-request` at `/series`, with the size and the limit",
};

/// URDF text of one spatial arm.
pub const URDF_BYTES: Limit = Limit {
    what: "URDF text of one manipulator (`urdf`)",
    flag: "max-urdf-bytes",
    variable: "GRASPMAP_MAX_URDF_BYTES",
    default: Limits::DEFAULT.urdf.max_bytes as u64,
    min: 1_024,
    max: 1 << 30,
    unit: Unit::Bytes,
    note: "",
    past: "422 `invalid-request` at `/manipulators/i/urdf`",
};

/// Links (and joints) of one URDF.
pub const URDF_LINKS: Limit = Limit {
    what: "`<link>` elements of one URDF, and as many `<joint>` elements",
    flag: "max-urdf-links",
    variable: "GRASPMAP_MAX_URDF_LINKS",
    default: Limits::DEFAULT.urdf.max_links as u64,
    min: 7,
    max: 1_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/manipulators/i/urdf`, before the links are read",
};

/// Characters of a scenario's `notes`.
pub const NOTES_CHARS: Limit = Limit {
    what: "characters of a scenario's `notes` (free text, stored with a job's request)",
    flag: "max-notes-chars",
    variable: "GRASPMAP_MAX_NOTES_CHARS",
    default: Limits::DEFAULT.max_notes_chars as u64,
    min: 1,
    max: 1 << 30,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/notes` (`/scenario/notes` in a job), with the length and \
           the limit",
};

/// Arm-configuration samples of a synchronous request.
pub const SYNC_SAMPLES: Limit = Limit {
    what: "synchronous arm-configuration samples (arms × candidates × branches × samples; a \
           spatial arm counts 16 solutions per candidate)",
    flag: "max-sync-samples",
    variable: "GRASPMAP_MAX_SYNC_SAMPLES",
    default: 2_000_000,
    min: 1,
    max: 100_000_000_000,
    unit: Unit::Count,
    note: "about 0.5 s of one core",
    past: "422 `too-large-for-sync`, pointer `\"\"`, with the size and the limit, pointing to \
           `POST /v1/jobs`",
};

/// Configurations of a synchronous request.
pub const SYNC_CONFIGURATIONS: Limit = Limit {
    what: "synchronous configurations (`k!/(k−n)!` × branch combinations; 16 solutions per \
           spatial arm)",
    flag: "max-sync-configurations",
    variable: "GRASPMAP_MAX_SYNC_CONFIGURATIONS",
    default: 20_000_000,
    min: 1,
    max: 1_000_000_000_000,
    unit: Unit::Count,
    note: "",
    past: "the same 422",
};

/// Ranking rows of `/v1/pairs`.
pub const TOP: Limit = Limit {
    what: "`top` of `/v1/pairs`",
    flag: "max-top",
    variable: "GRASPMAP_MAX_TOP",
    default: 1_000,
    min: 1,
    max: 1_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/top`",
};

/// Configurations of a cooperative map.
pub const MAP_CONFIGURATIONS: Limit = Limit {
    what: "configurations of a cooperative `/v1/map` (it scores and keeps every one)",
    flag: "max-map-configurations",
    variable: "GRASPMAP_MAX_MAP_CONFIGURATIONS",
    default: 250_000,
    min: 1,
    max: 100_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/candidates`",
};

/// Requests admitted at once.
pub const IN_FLIGHT: Limit = Limit {
    what: "evaluate/pairs/map requests in flight (running or queued)",
    flag: "max-in-flight",
    variable: "GRASPMAP_MAX_IN_FLIGHT",
    default: 64,
    min: 1,
    max: 100_000,
    unit: Unit::Count,
    note: "",
    past: "503 `overloaded` with `Retry-After`; `/readyz` 503",
};

/// Request bodies held at once.
pub const BODY_BYTES_IN_FLIGHT: Limit = Limit {
    what: "request bodies held at once, on every route (each counts its `Content-Length`, or the \
           body limit when sent in chunks, from before it is read until it is answered)",
    flag: "max-body-bytes-in-flight",
    variable: "GRASPMAP_MAX_BODY_BYTES_IN_FLIGHT",
    default: 64 * MIB,
    min: 1_024,
    max: 1 << 40,
    unit: Unit::Bytes,
    note: "32 bodies of the largest size; at least the body limit",
    past: "503 `overloaded` with `Retry-After`, before the body is read, and the connection is \
           closed",
};

/// A client's request id.
pub const REQUEST_ID_LENGTH: Limit = Limit {
    what: "characters of a client's `X-Request-Id` (visible ASCII)",
    flag: "max-request-id-length",
    variable: "GRASPMAP_MAX_REQUEST_ID_LENGTH",
    default: 200,
    min: 36,
    max: 8_192,
    unit: Unit::Count,
    note: "",
    past: "400 `bad-request-id`, with an id made here in the answer and the log (the client's \
           is neither echoed nor logged)",
};

/// The time a request may take.
pub const REQUEST_TIMEOUT: Limit = Limit {
    what: "request time",
    flag: "request-timeout",
    variable: "GRASPMAP_REQUEST_TIMEOUT",
    default: 30,
    min: 1,
    max: 3_600,
    unit: Unit::Seconds,
    note: "",
    past: "503 `timeout` with `Retry-After`",
};

/// Connections open at once.
pub const MAX_CONNECTIONS: Limit = Limit {
    what: "connections open at once",
    flag: "max-connections",
    variable: "GRASPMAP_MAX_CONNECTIONS",
    default: 1_024,
    min: 1,
    max: 1_000_000,
    unit: Unit::Count,
    note: "",
    past: "the oldest connection without a request in flight is closed for the new one; when \
           every one has a request in flight, the new one gets 503 `too-many-connections` with \
           `Retry-After` and is closed; logged, and counted on `/metrics`",
};

/// The head of a request.
pub const HEAD_BYTES: Limit = Limit {
    what: "request head (request line and headers; at most 100 headers)",
    flag: "max-head-bytes",
    variable: "GRASPMAP_MAX_HEAD_BYTES",
    default: 64 * 1024,
    min: 8_192,
    max: MIB,
    unit: Unit::Bytes,
    note: "",
    past: "431 `headers-too-large`, and the connection is closed",
};

/// The time to send a request's head.
pub const HEADER_TIMEOUT: Limit = Limit {
    what: "time to send a request's head, from the connection's opening or from a later \
           request's first byte",
    flag: "header-timeout",
    variable: "GRASPMAP_HEADER_TIMEOUT",
    default: 10,
    min: 1,
    max: 3_600,
    unit: Unit::Seconds,
    note: "",
    past: "408 `header-timeout` (when the socket takes it) and the connection is closed",
};

/// The time a kept-alive connection may wait for its next request.
pub const IDLE_TIMEOUT: Limit = Limit {
    what: "time a kept-alive connection may wait for its next request",
    flag: "idle-timeout",
    variable: "GRASPMAP_IDLE_TIMEOUT",
    default: 60,
    min: 1,
    max: 3_600,
    unit: Unit::Seconds,
    note: "",
    past: "the connection is closed",
};

/// The time a write may make no progress.
pub const WRITE_TIMEOUT: Limit = Limit {
    what: "time an answer's write may make no progress (a client that does not read)",
    flag: "write-timeout",
    variable: "GRASPMAP_WRITE_TIMEOUT",
    default: 30,
    min: 1,
    max: 3_600,
    unit: Unit::Seconds,
    note: "",
    past: "the connection is closed",
};

/// The time requests in flight get after a shutdown signal.
pub const SHUTDOWN_GRACE: Limit = Limit {
    what: "time the requests in flight get to finish after SIGTERM or SIGINT (connections \
           without one close at once)",
    flag: "shutdown-grace",
    variable: "GRASPMAP_SHUTDOWN_GRACE",
    default: 30,
    min: 1,
    max: 3_600,
    unit: Unit::Seconds,
    note: "",
    past: "the connections still open are dropped and the process exits",
};

/// Arm-configuration samples of a job.
pub const JOB_SAMPLES: Limit = Limit {
    what: "job arm-configuration samples",
    flag: "max-job-samples",
    variable: "GRASPMAP_MAX_JOB_SAMPLES",
    default: JobSettings::DEFAULT.max_samples,
    min: 1,
    max: 1_000_000_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `too-large-for-job`, pointer `\"\"`, with the size and the limit",
};

/// Configurations of a job.
pub const JOB_CONFIGURATIONS: Limit = Limit {
    what: "job configurations",
    flag: "max-job-configurations",
    variable: "GRASPMAP_MAX_JOB_CONFIGURATIONS",
    default: JobSettings::DEFAULT.max_configurations,
    min: 1,
    max: 1_000_000_000_000_000,
    unit: Unit::Count,
    note: "minutes of both cores",
    past: "the same 422",
};

/// Ranking rows of a job.
pub const JOB_TOP: Limit = Limit {
    what: "`top` of a job",
    flag: "max-job-top",
    variable: "GRASPMAP_MAX_JOB_TOP",
    default: JobSettings::DEFAULT.max_top as u64,
    min: 1,
    max: 1_000_000,
    unit: Unit::Count,
    note: "",
    past: "422 `invalid-request` at `/top`",
};

/// Jobs queued or running.
pub const JOB_QUEUE: Limit = Limit {
    what: "jobs queued or running",
    flag: "job-queue",
    variable: "GRASPMAP_JOB_QUEUE",
    default: JobSettings::DEFAULT.max_active,
    min: 1,
    max: 100_000,
    unit: Unit::Count,
    note: "",
    past: "503 `queue-full` with `Retry-After`; `/readyz` 503",
};

/// How long a finished job is kept.
pub const JOB_RETENTION: Limit = Limit {
    what: "finished jobs kept, by age",
    flag: "job-retention",
    variable: "GRASPMAP_JOB_RETENTION",
    default: JobSettings::DEFAULT.retention.as_secs(),
    min: 1,
    max: 10 * YEAR,
    unit: Unit::Seconds,
    note: "",
    past: "the reaper removes the job and its result; then `GET` is 404",
};

/// How many finished jobs are kept.
pub const JOBS_RETAINED: Limit = Limit {
    what: "finished jobs kept, by number",
    flag: "jobs-retained",
    variable: "GRASPMAP_JOBS_RETAINED",
    default: JobSettings::DEFAULT.retained,
    min: 1,
    max: 100_000_000,
    unit: Unit::Count,
    note: "",
    past: "the oldest finished job is removed; then `GET` is 404",
};

/// Every row, in the table's order.
pub const LIMITS: &[Limit] = &[
    BODY_BYTES,
    CANDIDATES,
    SAMPLES,
    ARMS,
    OUTLINE_VERTICES,
    SERIES,
    SERIES_SAMPLES,
    URDF_BYTES,
    URDF_LINKS,
    NOTES_CHARS,
    SYNC_SAMPLES,
    SYNC_CONFIGURATIONS,
    TOP,
    MAP_CONFIGURATIONS,
    IN_FLIGHT,
    BODY_BYTES_IN_FLIGHT,
    REQUEST_ID_LENGTH,
    REQUEST_TIMEOUT,
    MAX_CONNECTIONS,
    HEAD_BYTES,
    HEADER_TIMEOUT,
    IDLE_TIMEOUT,
    WRITE_TIMEOUT,
    SHUTDOWN_GRACE,
    JOB_SAMPLES,
    JOB_CONFIGURATIONS,
    JOB_TOP,
    JOB_QUEUE,
    JOB_RETENTION,
    JOBS_RETAINED,
];

/// The marker lines around the generated table in the documentation.
pub const BEGIN: &str = "<!-- limits table: generated from src/http/limits/table.rs -->";
/// The line after the table.
pub const END: &str = "<!-- end of the limits table -->";

/// The table as Markdown, between [`BEGIN`] and [`END`].
pub fn markdown() -> String {
    let mut out = format!(
        "{BEGIN}\n| limit | flag · variable | default | accepted | one past it |\n\
         | --- | --- | --- | --- | --- |\n"
    );
    for limit in LIMITS {
        let mut default = quantity(limit.default, limit.unit, Style::Plain);
        if !limit.note.is_empty() {
            let _ = write!(default, " ({})", limit.note);
        }
        let _ = writeln!(
            out,
            "| {} | `--{}` · `{}` | {default} | {} to {} | {} |",
            limit.what,
            limit.flag,
            limit.variable,
            quantity(limit.min, limit.unit, Style::Short),
            quantity(limit.max, limit.unit, Style::Short),
            limit.past,
        );
    }
    out.push_str(END);
    out.push('\n');
    out
}

/// How a number is written: in full with its unit's gloss (a default), or
/// as a power where one is shorter (a range's end).
#[derive(Clone, Copy)]
enum Style {
    Plain,
    Short,
}

/// `n` in `unit`: `2,097,152 bytes (2 MiB)`, `10⁶`, `2³⁰`, `604,800 s (7 days)`, `10 years`.
fn quantity(n: u64, unit: Unit, style: Style) -> String {
    match (unit, style) {
        (Unit::Count, Style::Plain) => grouped(n),
        (Unit::Count, Style::Short) => short(n),
        (Unit::Bytes, Style::Plain) if n >= MIB && n.is_multiple_of(MIB) => {
            format!("{} bytes ({} MiB)", grouped(n), n / MIB)
        }
        (Unit::Bytes, Style::Plain) => format!("{} bytes", grouped(n)),
        (Unit::Bytes, Style::Short) => short(n),
        (Unit::Seconds, Style::Short) if n >= YEAR && n.is_multiple_of(YEAR) => years(n / YEAR),
        (Unit::Seconds, Style::Plain) if n >= DAY && n.is_multiple_of(DAY) => {
            format!("{} s ({} days)", grouped(n), n / DAY)
        }
        (Unit::Seconds, _) => format!("{} s", grouped(n)),
    }
}

fn years(n: u64) -> String {
    if n == 1 {
        "1 year".to_owned()
    } else {
        format!("{n} years")
    }
}

/// `n` with thousands separators: `2,097,152`.
fn grouped(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

const SUPERSCRIPTS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];

/// A power of ten from 10⁵, or of two from 2²⁰, as such; else [`grouped`].
fn short(n: u64) -> String {
    let power = |base: u64, from: u32| {
        (from..64)
            .find(|&e| base.checked_pow(e) == Some(n))
            .map(|e| {
                let exponent: String = e
                    .to_string()
                    .chars()
                    .filter_map(|d| d.to_digit(10).map(|d| SUPERSCRIPTS[d as usize]))
                    .collect();
                format!("{base}{exponent}")
            })
    };
    power(10, 5)
        .or_else(|| power(2, 20))
        .unwrap_or_else(|| grouped(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_default_is_within_its_range_and_every_flag_and_variable_is_unique() {
        for limit in LIMITS {
            assert!(
                (limit.min..=limit.max).contains(&limit.default),
                "--{}: {} is not in {}..={}",
                limit.flag,
                limit.default,
                limit.min,
                limit.max
            );
            assert_eq!(
                limit.variable,
                format!(
                    "GRASPMAP_{}",
                    limit.flag.to_ascii_uppercase().replace('-', "_")
                ),
                "the variable is the flag's name"
            );
            let same = LIMITS.iter().filter(|l| l.flag == limit.flag).count();
            assert_eq!(same, 1, "--{} is in the table {same} times", limit.flag);
        }
    }

    #[test]
    fn numbers_are_written_in_full_or_as_the_powers_the_docs_use() {
        assert_eq!(grouped(0), "0");
        assert_eq!(grouped(999), "999");
        assert_eq!(grouped(1_000), "1,000");
        assert_eq!(grouped(2_097_152), "2,097,152");
        assert_eq!(short(100_000), "10⁵");
        assert_eq!(short(1_000_000_000_000_000), "10¹⁵");
        assert_eq!(short(1 << 30), "2³⁰");
        assert_eq!(short(10_000), "10,000");
        assert_eq!(short(3_600), "3,600");
        assert_eq!(
            quantity(2 * MIB, Unit::Bytes, Style::Plain),
            "2,097,152 bytes (2 MiB)"
        );
        assert_eq!(
            quantity(7 * DAY, Unit::Seconds, Style::Plain),
            "604,800 s (7 days)"
        );
        assert_eq!(quantity(10 * YEAR, Unit::Seconds, Style::Short), "10 years");
        assert_eq!(quantity(30, Unit::Seconds, Style::Plain), "30 s");
    }

    #[test]
    fn the_documentations_limits_table_is_this_table() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files = vec![root.join("README.md")];
        if let Ok(docs) = std::fs::read_dir(root.join("docs")) {
            files.extend(
                docs.filter_map(Result::ok)
                    .map(|e| e.path())
                    .filter(|p| p.extension().is_some_and(|e| e == "md")),
            );
        }
        let mut found = Vec::new();
        for file in &files {
            let text = std::fs::read_to_string(file).unwrap_or_default();
            if let Some(start) = text.find(BEGIN) {
                let end = text[start..]
                    .find(END)
                    .map_or(text.len(), |e| start + e + END.len() + 1);
                found.push((file.clone(), text[start..end.min(text.len())].to_owned()));
            }
        }
        assert_eq!(
            found.len(),
            1,
            "the limits table must be in exactly one of README.md and docs/*.md, between \
             {BEGIN:?} and {END:?}; found in {:?}",
            found.iter().map(|(f, _)| f).collect::<Vec<_>>()
        );
        let (file, table) = &found[0];
        assert_eq!(
            table,
            &markdown(),
            "{} holds another limits table than the code's; replace it with:\n{}",
            file.display(),
            markdown()
        );
    }
}
