//! The command line: `graspmap evaluate FILE`, `graspmap pairs FILE`,
//! `graspmap map FILE -o map.svg|map.png`, `graspmap serve`,
//! `graspmap openapi`, `graspmap healthcheck`. Answers go to stdout as the
//! JSON answers described in docs/scenario.md (a map goes to its file); bad input goes to
//! stderr, one `pointer: detail` line per problem, with exit status 2, and so does each
//! of an answer's warnings (`graspmap: warning: pointer: detail`). Every
//! `serve` setting can also come from its `GRASPMAP_*` environment variable.

use std::io::{IsTerminal, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

use clap::{Args, Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;

use crate::http::auth::{keys_in_file, DEFAULT_OPEN_ROUTES};
use crate::http::connection::Timeouts;
use crate::http::connections::ConnectionSettings;
use crate::http::limits::table as limit;
use crate::http::server::{self, Config, DEFAULT_DB_CONNECTIONS};
use crate::http::{ApiKeys, HttpSettings, OpenRoutes, ServiceLimits};
use crate::jobs::JobSettings;
use crate::service::scenario::{
    parse_json, EvaluateRequest, EvaluateTask, FieldError, Limits, MapRequest, PairsRequest,
    PairsTask, ParseError, Warning, WireArm,
};
use crate::service::spatial::work::{Progress, Unanswered};
use crate::service::urdf::UrdfLimits;
use crate::service::work;
use graspmap_engine::compute::Pool;

/// The most ranking rows the command line answers (it has no HTTP limits).
const CLI_MAX_TOP: usize = 1_000_000;

/// The most configurations a cooperative map of the command line keeps
/// (it keeps each one to give every candidate its best value).
const CLI_MAX_MAP: u64 = CLI_MAX_TOP as u64;

/// Grasp planning with the Multiple Aspect Grasp (MAG) index.
#[derive(Debug, Parser)]
#[command(name = "graspmap", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// One arm: every candidate × branch (the body of `POST /v1/evaluate`).
    Evaluate {
        /// A scenario file (JSON, docs/scenario.md), e.g. examples/paper.json.
        file: PathBuf,
        /// The arm to evaluate (default: the request's, else the first).
        #[arg(long)]
        manipulator: Option<String>,
        /// CPU threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Cooperating arms: the ranking of pairs (the body of `POST /v1/pairs`).
    Pairs {
        /// A scenario file (JSON, docs/scenario.md), e.g. examples/paper.json.
        file: PathBuf,
        /// Ranking rows to print (default: the request's, else 20).
        #[arg(long)]
        top: Option<u64>,
        /// The cooperating arms, comma-separated (default: the first two).
        #[arg(long, value_delimiter = ',')]
        arms: Option<Vec<String>>,
        /// CPU threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// The Object Grasping Map of an evaluation (or, with `--pairs`, of the
    /// pair ranking), as SVG or PNG by the extension of `-o`.
    Map {
        /// A scenario file (JSON, docs/scenario.md), e.g. examples/paper.json.
        file: PathBuf,
        /// The picture to write: `map.svg` or `map.png`.
        #[arg(short, long)]
        output: PathBuf,
        /// The term shown: mag, c, d, r or peak_torque_ratio (default: the
        /// file's `term`, else mag).
        #[arg(long)]
        term: Option<crate::service::scenario::Term>,
        /// The branch shown per candidate: best, positive or negative
        /// (default: the file's `branch`, else best; a spatial map takes
        /// best only).
        #[arg(long)]
        branch: Option<crate::service::scenario::BranchChoice>,
        /// The arm to evaluate (default: the file's `manipulator`, else the first).
        #[arg(long)]
        manipulator: Option<String>,
        /// Map the cooperation of two arms instead: each candidate's best
        /// value over the configurations that use it, the best pairs drawn
        /// as segments (a file with `arms` maps their cooperation too).
        #[arg(long)]
        pairs: bool,
        /// With `--pairs`: the cooperating arms, comma-separated (default:
        /// the file's `arms`, else the first two).
        #[arg(long, value_delimiter = ',')]
        arms: Option<Vec<String>>,
        /// How many of the best pairs to draw, 1 to 50 (default: the
        /// file's `top`, else 5).
        #[arg(long)]
        top: Option<u64>,
        /// The picture's width, px, 200 to 4096 (default: the file's
        /// `width`, else 800).
        #[arg(long)]
        width: Option<u32>,
        /// The picture's height, px, 200 to 4096 (default: the file's
        /// `height`, else 560).
        #[arg(long)]
        height: Option<u32>,
        /// Filled bands between the least and the greatest value, 1 to 64
        /// (default: the file's `bands`, else 10).
        #[arg(long)]
        bands: Option<u32>,
        /// CPU threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
    },
    /// Serve the HTTP/JSON API (docs/http-api.md) until SIGTERM or SIGINT.
    Serve(Box<ServeArgs>),
    /// Print the OpenAPI document (the committed `openapi/openapi.json`).
    Openapi,
    /// Exit 0 when the service at `--addr` answers `GET /healthz` with 200
    /// (for container health checks; no curl needed).
    Healthcheck {
        /// The service's address.
        #[arg(long, env = "GRASPMAP_ADDR", default_value = "127.0.0.1:8080")]
        addr: SocketAddr,
    },
}

/// How log lines are written (to stderr).
#[derive(Debug, Clone, Copy, ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line.
    Json,
}

/// A `usize` flag accepted only within `range` (clap rejects the rest at
/// start-up with the flag, the value and the range).
fn within(range: std::ops::RangeInclusive<u64>) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(range)
}

/// A `u64` flag accepted only within `range`.
fn within_u64(range: std::ops::RangeInclusive<u64>) -> clap::builder::RangedU64ValueParser<u64> {
    clap::builder::RangedU64ValueParser::<u64>::new().range(range)
}

/// The settings of `graspmap serve`; each also from its environment variable.
/// Every limit is checked at start-up: zero, and values far beyond what the
/// service can honour (the upper ends of the ranges, in the limits table of
/// docs/operations.md), are refused with a message naming the flag.
#[derive(Debug, Args)]
struct ServeArgs {
    /// The address to listen on.
    #[arg(long, env = "GRASPMAP_ADDR", default_value = "127.0.0.1:8080")]
    addr: SocketAddr,
    /// CPU threads for the engine (0: one per core).
    #[arg(long, env = "GRASPMAP_THREADS", default_value_t = 0, value_parser = within(0..=1024))]
    threads: usize,
    /// Evaluate/pairs requests admitted at once (running or queued); the
    /// next one is shed with 503 and Retry-After.
    #[arg(long = limit::IN_FLIGHT.flag, env = limit::IN_FLIGHT.variable,
          default_value_t = limit::IN_FLIGHT.default_as::<usize>(), value_parser = limit::IN_FLIGHT.parser::<usize>())]
    max_in_flight: usize,
    /// Seconds a request may take before it is answered 503.
    #[arg(long = limit::REQUEST_TIMEOUT.flag, env = limit::REQUEST_TIMEOUT.variable,
          default_value_t = limit::REQUEST_TIMEOUT.default_as::<u64>(), value_parser = limit::REQUEST_TIMEOUT.parser::<u64>())]
    request_timeout: u64,
    /// The largest request body accepted, bytes.
    #[arg(long = limit::BODY_BYTES.flag, env = limit::BODY_BYTES.variable,
          default_value_t = limit::BODY_BYTES.default_as::<usize>(), value_parser = limit::BODY_BYTES.parser::<usize>())]
    body_limit: usize,
    /// Bytes of request bodies held at once (each its Content-Length, or
    /// the body limit when sent in chunks); the next body is shed with 503
    /// and Retry-After before it is read. At least the body limit.
    #[arg(long = limit::BODY_BYTES_IN_FLIGHT.flag, env = limit::BODY_BYTES_IN_FLIGHT.variable,
          default_value_t = limit::BODY_BYTES_IN_FLIGHT.default_as::<u64>(),
          value_parser = limit::BODY_BYTES_IN_FLIGHT.parser::<u64>())]
    max_body_bytes_in_flight: u64,
    /// Characters of a client's X-Request-Id (visible ASCII); a longer one
    /// is answered 400.
    #[arg(long = limit::REQUEST_ID_LENGTH.flag, env = limit::REQUEST_ID_LENGTH.variable,
          default_value_t = limit::REQUEST_ID_LENGTH.default_as::<usize>(),
          value_parser = limit::REQUEST_ID_LENGTH.parser::<usize>())]
    max_request_id_length: usize,
    /// Candidates a scenario may list or generate.
    #[arg(long = limit::CANDIDATES.flag, env = limit::CANDIDATES.variable,
          default_value_t = limit::CANDIDATES.default_as::<usize>(), value_parser = limit::CANDIDATES.parser::<usize>())]
    max_candidates: usize,
    /// Trajectory samples a scenario may ask for.
    #[arg(long = limit::SAMPLES.flag, env = limit::SAMPLES.variable,
          default_value_t = limit::SAMPLES.default_as::<usize>(), value_parser = limit::SAMPLES.parser::<usize>())]
    max_samples: usize,
    /// Manipulators a scenario may list.
    #[arg(long = limit::ARMS.flag, env = limit::ARMS.variable,
          default_value_t = limit::ARMS.default_as::<usize>(), value_parser = limit::ARMS.parser::<usize>())]
    max_arms: usize,
    /// Vertices of the outline and its holes together.
    #[arg(long = limit::OUTLINE_VERTICES.flag, env = limit::OUTLINE_VERTICES.variable,
          default_value_t = limit::OUTLINE_VERTICES.default_as::<usize>(), value_parser = limit::OUTLINE_VERTICES.parser::<usize>())]
    max_outline_vertices: usize,
    /// Time series (`series`) one evaluation may ask for.
    #[arg(long = limit::SERIES.flag, env = limit::SERIES.variable,
          default_value_t = limit::SERIES.default_as::<usize>(), value_parser = limit::SERIES.parser::<usize>())]
    max_series: usize,
    /// Samples of an evaluation's time series together (`series` ×
    /// trajectory samples): they are most of the answer's bytes.
    #[arg(long = limit::SERIES_SAMPLES.flag, env = limit::SERIES_SAMPLES.variable,
          default_value_t = limit::SERIES_SAMPLES.default_as::<u64>(),
          value_parser = limit::SERIES_SAMPLES.parser::<u64>())]
    max_series_samples: u64,
    /// Bytes of URDF text one spatial manipulator may give.
    #[arg(long = limit::URDF_BYTES.flag, env = limit::URDF_BYTES.variable,
          default_value_t = limit::URDF_BYTES.default_as::<usize>(), value_parser = limit::URDF_BYTES.parser::<usize>())]
    max_urdf_bytes: usize,
    /// `<link>` elements (and as many `<joint>` elements) one URDF may have.
    #[arg(long = limit::URDF_LINKS.flag, env = limit::URDF_LINKS.variable,
          default_value_t = limit::URDF_LINKS.default_as::<usize>(), value_parser = limit::URDF_LINKS.parser::<usize>())]
    max_urdf_links: usize,
    /// Characters of a scenario's `notes`.
    #[arg(long = limit::NOTES_CHARS.flag, env = limit::NOTES_CHARS.variable,
          default_value_t = limit::NOTES_CHARS.default_as::<usize>(), value_parser = limit::NOTES_CHARS.parser::<usize>())]
    max_notes_chars: usize,
    /// Arm-configuration samples (arms × candidates × branches × samples)
    /// a synchronous request may need.
    #[arg(long = limit::SYNC_SAMPLES.flag, env = limit::SYNC_SAMPLES.variable,
          default_value_t = limit::SYNC_SAMPLES.default_as::<u64>(), value_parser = limit::SYNC_SAMPLES.parser::<u64>())]
    max_sync_samples: u64,
    /// Configurations (assignments × branch combinations) a synchronous
    /// request may need.
    #[arg(long = limit::SYNC_CONFIGURATIONS.flag, env = limit::SYNC_CONFIGURATIONS.variable,
          default_value_t = limit::SYNC_CONFIGURATIONS.default_as::<u64>(), value_parser = limit::SYNC_CONFIGURATIONS.parser::<u64>())]
    max_sync_configurations: u64,
    /// The largest `top` of `/v1/pairs`.
    #[arg(long = limit::TOP.flag, env = limit::TOP.variable,
          default_value_t = limit::TOP.default_as::<usize>(), value_parser = limit::TOP.parser::<usize>())]
    max_top: usize,
    /// Configurations a cooperative `/v1/map` may score (it keeps them all).
    #[arg(long = limit::MAP_CONFIGURATIONS.flag, env = limit::MAP_CONFIGURATIONS.variable,
          default_value_t = limit::MAP_CONFIGURATIONS.default_as::<u64>(), value_parser = limit::MAP_CONFIGURATIONS.parser::<u64>())]
    max_map_configurations: u64,
    /// Connections open at once; at the cap the oldest one without a
    /// request in flight is closed for a new one, and a new one is refused
    /// with 503 when every one has a request in flight.
    #[arg(long = limit::MAX_CONNECTIONS.flag, env = limit::MAX_CONNECTIONS.variable,
          default_value_t = limit::MAX_CONNECTIONS.default_as::<usize>(),
          value_parser = limit::MAX_CONNECTIONS.parser::<usize>())]
    max_connections: usize,
    /// The largest request head (request line and headers), bytes.
    #[arg(long = limit::HEAD_BYTES.flag, env = limit::HEAD_BYTES.variable,
          default_value_t = limit::HEAD_BYTES.default_as::<usize>(),
          value_parser = limit::HEAD_BYTES.parser::<usize>())]
    max_head_bytes: usize,
    /// Seconds a client has to send a request's head, from the
    /// connection's opening or from a later request's first byte.
    #[arg(long = limit::HEADER_TIMEOUT.flag, env = limit::HEADER_TIMEOUT.variable,
          default_value_t = limit::HEADER_TIMEOUT.default_as::<u64>(),
          value_parser = limit::HEADER_TIMEOUT.parser::<u64>())]
    header_timeout: u64,
    /// Seconds a kept-alive connection may wait for its next request.
    #[arg(long = limit::IDLE_TIMEOUT.flag, env = limit::IDLE_TIMEOUT.variable,
          default_value_t = limit::IDLE_TIMEOUT.default_as::<u64>(),
          value_parser = limit::IDLE_TIMEOUT.parser::<u64>())]
    idle_timeout: u64,
    /// Seconds an answer's write may make no progress before the
    /// connection is closed (a client that does not read).
    #[arg(long = limit::WRITE_TIMEOUT.flag, env = limit::WRITE_TIMEOUT.variable,
          default_value_t = limit::WRITE_TIMEOUT.default_as::<u64>(),
          value_parser = limit::WRITE_TIMEOUT.parser::<u64>())]
    write_timeout: u64,
    /// Seconds the requests in flight get to finish after SIGTERM or
    /// SIGINT; the connections still open then are dropped.
    #[arg(long = limit::SHUTDOWN_GRACE.flag, env = limit::SHUTDOWN_GRACE.variable,
          default_value_t = limit::SHUTDOWN_GRACE.default_as::<u64>(),
          value_parser = limit::SHUTDOWN_GRACE.parser::<u64>())]
    shutdown_grace: u64,
    /// Browser origins allowed by CORS, comma-separated (`*`: any; default none).
    #[arg(long, env = "GRASPMAP_CORS_ORIGINS", value_delimiter = ',')]
    cors_origins: Vec<String>,
    /// API keys, comma-separated: every route but the open ones then needs
    /// `Authorization: Bearer <key>` (default none: every route is open).
    #[arg(long, env = "GRASPMAP_API_KEYS", hide_env_values = true)]
    api_keys: Option<Secret>,
    /// A file of API keys, one per line (blank lines and `#` comments
    /// skipped), used with --api-keys if both are given.
    #[arg(long, env = "GRASPMAP_API_KEYS_FILE")]
    api_keys_file: Option<PathBuf>,
    /// Route groups that need no key when keys are configured,
    /// comma-separated: health, readiness, metrics, docs, web, or none.
    #[arg(long, env = "GRASPMAP_OPEN_ROUTES", value_delimiter = ',',
          default_value = DEFAULT_OPEN_ROUTES)]
    open_routes: Vec<String>,
    /// Seconds a shed client is told to wait (Retry-After).
    #[arg(long, env = "GRASPMAP_RETRY_AFTER", default_value_t = 1, value_parser = within_u64(1..=3_600))]
    retry_after: u64,
    /// The job database: a SQLite file, created if missing, or a
    /// `postgres://user:password@host:port/database` URL that several
    /// replicas share.
    #[arg(
        long,
        env = "GRASPMAP_DB",
        default_value = "graspmap.db",
        hide_env_values = true
    )]
    db: String,
    /// Connections to the job database at most (PostgreSQL: at least 2).
    #[arg(long, env = "GRASPMAP_DB_POOL", default_value_t = DEFAULT_DB_CONNECTIONS,
          value_parser = clap::value_parser!(u32).range(1..=1_000))]
    db_pool: u32,
    /// Jobs computed at once (each sweeps on the whole CPU pool).
    #[arg(long, env = "GRASPMAP_JOB_WORKERS", default_value_t = JobSettings::default().workers,
          value_parser = within(1..=64))]
    job_workers: usize,
    /// Jobs queued or running at most; the next submission is answered 503.
    #[arg(long = limit::JOB_QUEUE.flag, env = limit::JOB_QUEUE.variable,
          default_value_t = limit::JOB_QUEUE.default_as::<u64>(), value_parser = limit::JOB_QUEUE.parser::<u64>())]
    job_queue: u64,
    /// Seconds a finished job and its result are kept (default 7 days).
    #[arg(long = limit::JOB_RETENTION.flag, env = limit::JOB_RETENTION.variable,
          default_value_t = limit::JOB_RETENTION.default_as::<u64>(), value_parser = limit::JOB_RETENTION.parser::<u64>())]
    job_retention: u64,
    /// Finished jobs kept at most: the reaper removes the oldest beyond.
    #[arg(long = limit::JOBS_RETAINED.flag, env = limit::JOBS_RETAINED.variable,
          default_value_t = limit::JOBS_RETAINED.default_as::<u64>(), value_parser = limit::JOBS_RETAINED.parser::<u64>())]
    jobs_retained: u64,
    /// Seconds a chunk's lease lasts without renewal.
    #[arg(long, env = "GRASPMAP_JOB_LEASE", default_value_t = JobSettings::default().lease.as_secs(),
          value_parser = within_u64(1..=3_600))]
    job_lease: u64,
    /// Claims of a chunk before it and its job fail.
    #[arg(long, env = "GRASPMAP_JOB_ATTEMPTS", default_value_t = JobSettings::default().max_attempts,
          value_parser = within_u64(1..=100))]
    job_attempts: u64,
    /// Configurations per job chunk (the unit of work that is stored and resumed).
    #[arg(long, env = "GRASPMAP_JOB_CHUNK", default_value_t = JobSettings::default().chunk_configurations,
          value_parser = within_u64(1..=1_000_000_000_000))]
    job_chunk: u64,
    /// Arm-configuration samples a job may need.
    #[arg(long = limit::JOB_SAMPLES.flag, env = limit::JOB_SAMPLES.variable,
          default_value_t = limit::JOB_SAMPLES.default_as::<u64>(), value_parser = limit::JOB_SAMPLES.parser::<u64>())]
    max_job_samples: u64,
    /// Configurations a job may need.
    #[arg(long = limit::JOB_CONFIGURATIONS.flag, env = limit::JOB_CONFIGURATIONS.variable,
          default_value_t = limit::JOB_CONFIGURATIONS.default_as::<u64>(), value_parser = limit::JOB_CONFIGURATIONS.parser::<u64>())]
    max_job_configurations: u64,
    /// The largest `top` of a job.
    #[arg(long = limit::JOB_TOP.flag, env = limit::JOB_TOP.variable,
          default_value_t = limit::JOB_TOP.default_as::<usize>(), value_parser = limit::JOB_TOP.parser::<usize>())]
    max_job_top: usize,
    /// Log format; the level comes from RUST_LOG (default `info`).
    #[arg(long, env = "GRASPMAP_LOG_FORMAT", value_enum, default_value_t = LogFormat::Text)]
    log_format: LogFormat,
}

/// A secret from the command line or the environment: `Debug` hides it.
#[derive(Clone)]
struct Secret(String);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Secret(..)")
    }
}

impl std::str::FromStr for Secret {
    type Err = std::convert::Infallible;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(Self(s.to_owned()))
    }
}

impl ServeArgs {
    /// The keys of --api-keys and --api-keys-file, checked; a file that
    /// cannot be read or holds no key is an error.
    fn api_keys(&self) -> Result<ApiKeys, Failure> {
        let mut keys: Vec<(String, String)> = Vec::new();
        if let Some(Secret(list)) = &self.api_keys {
            if !list.trim().is_empty() {
                for (i, key) in list.split(',').enumerate() {
                    let place = format!("number {} of --api-keys (GRASPMAP_API_KEYS)", i + 1);
                    keys.push((place, key.trim().to_owned()));
                }
            }
        }
        if let Some(path) = &self.api_keys_file {
            let file = path.display();
            let text = std::fs::read_to_string(path).map_err(|e| {
                Failure::Other(format!("cannot read the API keys file {file}: {e}"))
            })?;
            let found = keys_in_file(&text);
            if found.is_empty() {
                return Err(Failure::Other(format!(
                    "the API keys file {file} holds no key (one per line; blank lines and # comments are skipped)"
                )));
            }
            for (line, key) in found {
                keys.push((format!("on line {line} of {file}"), key.to_owned()));
            }
        }
        ApiKeys::new(
            keys.iter()
                .map(|(place, key)| (place.clone(), key.as_str())),
        )
        .map_err(Failure::Other)
    }

    fn config(&self) -> Result<Config, Failure> {
        if self.max_body_bytes_in_flight < self.body_limit as u64 {
            return Err(Failure::Other(format!(
                "--{} ({}) is {} bytes, less than --{} ({}), {} bytes: a body of the largest \
                 size could never be read",
                limit::BODY_BYTES_IN_FLIGHT.flag,
                limit::BODY_BYTES_IN_FLIGHT.variable,
                self.max_body_bytes_in_flight,
                limit::BODY_BYTES.flag,
                limit::BODY_BYTES.variable,
                self.body_limit
            )));
        }
        let limits = ServiceLimits {
            scenario: Limits {
                max_candidates: self.max_candidates,
                max_samples: self.max_samples,
                max_arms: self.max_arms,
                max_outline_vertices: self.max_outline_vertices,
                max_series: self.max_series,
                urdf: UrdfLimits {
                    max_bytes: self.max_urdf_bytes,
                    max_links: self.max_urdf_links,
                },
                max_notes_chars: self.max_notes_chars,
            },
            max_sync_samples: self.max_sync_samples,
            max_sync_configurations: self.max_sync_configurations,
            max_top: self.max_top,
            max_body_bytes: self.body_limit,
            max_map_configurations: self.max_map_configurations,
            max_series_samples: self.max_series_samples,
            max_body_bytes_in_flight: self.max_body_bytes_in_flight,
            max_request_id_length: self.max_request_id_length,
        };
        Ok(Config {
            addr: self.addr,
            threads: self.threads,
            http: HttpSettings {
                limits,
                max_in_flight: self.max_in_flight,
                request_timeout: Duration::from_secs(self.request_timeout),
                retry_after_secs: self.retry_after,
                cors_origins: self
                    .cors_origins
                    .iter()
                    .filter(|o| !o.is_empty())
                    .cloned()
                    .collect(),
                api_keys: self.api_keys()?,
                open_routes: OpenRoutes::parse(&self.open_routes).map_err(|e| {
                    Failure::Other(format!("--open-routes (GRASPMAP_OPEN_ROUTES): {e}"))
                })?,
            },
            db: self.db.clone(),
            db_connections: self.db_pool,
            jobs: JobSettings {
                workers: self.job_workers,
                max_active: self.job_queue,
                retention: Duration::from_secs(self.job_retention),
                retained: self.jobs_retained,
                lease: Duration::from_secs(self.job_lease),
                max_attempts: self.job_attempts,
                chunk_configurations: self.job_chunk,
                max_samples: self.max_job_samples,
                max_configurations: self.max_job_configurations,
                max_top: self.max_job_top,
            },
            connections: ConnectionSettings {
                timeouts: Timeouts {
                    header: Duration::from_secs(self.header_timeout),
                    idle: Duration::from_secs(self.idle_timeout),
                    write: Duration::from_secs(self.write_timeout),
                },
                max_connections: self.max_connections,
                max_head_bytes: self.max_head_bytes,
                shutdown_grace: Duration::from_secs(self.shutdown_grace),
            },
        })
    }
}

fn init_logging(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    match format {
        LogFormat::Text => builder.init(),
        LogFormat::Json => builder.json().init(),
    }
}

fn serve(args: &ServeArgs) -> Result<(), Failure> {
    init_logging(args.log_format);
    let config = args.config()?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| Failure::Other(format!("cannot start the async runtime: {e}")))?;
    runtime.block_on(async {
        let app = server::build(config)
            .await
            .map_err(|e| Failure::Other(format!("cannot start: {e}")))?;
        let addr = app
            .local_addr()
            .map_err(|e| Failure::Other(e.to_string()))?;
        tracing::info!(%addr, threads = app.state().compute.threads(), "graspmap serving");
        app.run()
            .await
            .map_err(|e| Failure::Other(format!("serving failed: {e}")))
    })
}

/// `GET /healthz` over a plain socket: a few lines of std, no HTTP client.
fn healthcheck(addr: SocketAddr) -> Result<(), Failure> {
    let fail = |e: std::io::Error| Failure::Other(format!("{addr} is not healthy: {e}"));
    let timeout = Duration::from_secs(3);
    let mut stream = TcpStream::connect_timeout(&addr, timeout).map_err(fail)?;
    stream.set_read_timeout(Some(timeout)).map_err(fail)?;
    write!(
        stream,
        "GET /healthz HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n\r\n"
    )
    .map_err(fail)?;
    let mut reply = String::new();
    stream.read_to_string(&mut reply).map_err(fail)?;
    match reply.split(' ').nth(1) {
        Some("200") => Ok(()),
        other => Err(Failure::Other(format!(
            "{addr} answered /healthz with status {}",
            other.unwrap_or("none")
        ))),
    }
}

/// Bad input or a failure, as the command line reports it.
enum Failure {
    Input(Vec<FieldError>),
    Other(String),
}

fn read<T: serde::de::DeserializeOwned>(file: &PathBuf) -> Result<T, Failure> {
    let bytes = std::fs::read(file)
        .map_err(|e| Failure::Other(format!("cannot read {}: {e}", file.display())))?;
    parse_json(&bytes).map_err(|e| match e {
        ParseError::Syntax { detail } => Failure::Input(vec![FieldError {
            pointer: String::new(),
            detail: format!("malformed JSON: {detail}"),
        }]),
        ParseError::Data(errors) => Failure::Input(errors),
    })
}

/// Reads each manipulator's `urdf_file`, relative to the directory of the
/// scenario file `scenario`, into its `urdf` (the command line only: HTTP
/// reads no files). A file that cannot be read, is larger than the URDF
/// size limit, or is given beside `urdf` is a problem at its
/// `/manipulators/i/urdf_file`.
fn read_urdf_files(arms: &mut [WireArm], scenario: &Path, limits: &Limits) -> Result<(), Failure> {
    let dir = scenario.parent().unwrap_or(Path::new(""));
    let mut errors = Vec::new();
    for (i, arm) in arms.iter_mut().enumerate() {
        let Some(name) = arm.urdf_file.take() else {
            continue;
        };
        let pointer = format!("/manipulators/{i}/urdf_file");
        if arm.urdf.is_some() {
            errors.push(FieldError {
                pointer,
                detail: "is given beside `urdf`; give the URDF once, as text or as a file".into(),
            });
            continue;
        }
        let path = dir.join(&name);
        let max = limits.urdf.max_bytes;
        let text = std::fs::File::open(&path).and_then(|file| {
            let mut text = String::new();
            // One byte more than the limit tells a file that is too long.
            file.take(max as u64 + 1).read_to_string(&mut text)?;
            Ok(text)
        });
        match text {
            Ok(text) if text.len() > max => errors.push(FieldError {
                pointer,
                detail: format!(
                    "names {}, more than {max} bytes of URDF, the limit per manipulator",
                    path.display()
                ),
            }),
            Ok(text) => arm.urdf = Some(text),
            Err(e) => errors.push(FieldError {
                pointer,
                detail: format!(
                    "cannot read {} (relative to the scenario file): {e}",
                    path.display()
                ),
            }),
        }
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(Failure::Input(errors))
    }
}

fn pool(threads: usize) -> Result<Pool, Failure> {
    Pool::new(threads).map_err(|e| Failure::Other(format!("cannot start the CPU pool: {e}")))
}

/// A progress bar on stderr while it is a terminal; a hidden one (nothing
/// drawn) when stderr is a file or a pipe.
fn progress_bar() -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(0);
    if let Ok(style) = ProgressStyle::with_template("{msg} {wide_bar} {pos}/{len} {eta}") {
        bar.set_style(style);
    }
    bar
}

/// Shows how far the work is on `bar` (called from any pool thread).
fn show(bar: &ProgressBar, progress: Progress) {
    let (what, done, total) = match progress {
        Progress::Preparing(step) => ("IK and tracking (arm × candidate)", step.done, step.total),
        Progress::Sweeping { done, total } => ("configurations", done, total),
    };
    if bar.length() != Some(total) {
        bar.set_message(what);
        bar.set_length(total);
    }
    bar.set_position(done);
}

/// The engine's refusal (the command line never cancels) as a failure.
fn other(error: graspmap_engine::Error) -> Failure {
    Failure::Other(error.to_string())
}

fn print(body: &impl Serialize) -> Result<(), Failure> {
    let text = serde_json::to_string_pretty(body).map_err(|e| Failure::Other(e.to_string()))?;
    println!("{text}");
    Ok(())
}

/// An answer's warnings on stderr, one `pointer: detail` line each.
fn warn(warnings: &[Warning]) {
    for w in warnings {
        eprintln!("graspmap: warning: {}: {}", w.pointer, w.detail);
    }
}

fn run(cli: Cli) -> Result<(), Failure> {
    let limits = Limits::default();
    match cli.command {
        Command::Evaluate {
            file,
            manipulator,
            threads,
        } => {
            let mut req: EvaluateRequest = read(&file)?;
            read_urdf_files(&mut req.manipulators, &file, &limits)?;
            if manipulator.is_some() {
                req.manipulator = manipulator;
            }
            let stop = AtomicBool::new(false);
            // The body of POST /v1/evaluate, `pareto` and `series` included.
            match req.validate_task(&limits).map_err(Failure::Input)? {
                EvaluateTask::Planar(w) => {
                    let answer = w.answer(&pool(threads)?, &stop).map_err(other)?;
                    warn(&answer.warnings);
                    print(&answer)
                }
                EvaluateTask::Spatial(w) => {
                    let bar = progress_bar();
                    let answer = w.answer(&pool(threads)?, &stop, &|p| show(&bar, p));
                    bar.finish_and_clear();
                    let answer = answer.map_err(|e| match e {
                        Unanswered::Engine(e) => other(e),
                        Unanswered::Invalid(errors) => Failure::Input(errors),
                    })?;
                    warn(&answer.warnings);
                    print(&answer)
                }
            }
        }
        Command::Pairs {
            file,
            top,
            arms,
            threads,
        } => {
            let mut req: PairsRequest = read(&file)?;
            read_urdf_files(&mut req.manipulators, &file, &limits)?;
            if top.is_some() {
                req.top = top;
            }
            if arms.is_some() {
                req.arms = arms;
            }
            let stop = AtomicBool::new(false);
            // The body of POST /v1/pairs, `pareto` included.
            match req
                .validate_task(&limits, CLI_MAX_TOP)
                .map_err(Failure::Input)?
            {
                PairsTask::Planar(w) => {
                    let bar = progress_bar();
                    let total =
                        work::Cost::of(&w.scenario, w.arms.len()).map_or(0, |c| c.configurations);
                    let swept = |done| show(&bar, Progress::Sweeping { done, total });
                    let answer = w.answer(&pool(threads)?, &stop, &swept);
                    bar.finish_and_clear();
                    let answer = answer.map_err(other)?;
                    warn(&answer.warnings);
                    print(&answer)
                }
                PairsTask::Spatial(w) => {
                    let bar = progress_bar();
                    let answer = w.answer(&pool(threads)?, &stop, &|p| show(&bar, p));
                    bar.finish_and_clear();
                    let answer = answer.map_err(other)?;
                    warn(&answer.warnings);
                    print(&answer)
                }
            }
        }
        Command::Map {
            file,
            output,
            term,
            branch,
            manipulator,
            pairs,
            arms,
            top,
            width,
            height,
            bands,
            threads,
        } => {
            use crate::map::work::{draw, Format, MapFailure};
            let format = match output.extension().and_then(|e| e.to_str()) {
                Some("svg") => Format::Svg,
                Some("png") => Format::Png,
                _ => {
                    return Err(Failure::Other(format!(
                        "{}: the output must end in .svg or .png",
                        output.display()
                    )))
                }
            };
            // The body of POST /v1/map, each flag given in place of its field.
            let mut req: MapRequest = read(&file)?;
            read_urdf_files(&mut req.manipulators, &file, &limits)?;
            if pairs {
                let first_two = || req.manipulators.iter().take(2).map(|a| a.name.clone());
                req.arms = arms
                    .or(req.arms.take())
                    .or_else(|| Some(first_two().collect()));
            }
            // `or`: the file's value where no flag is given.
            req.manipulator = manipulator.or(req.manipulator);
            req.term = term.or(req.term);
            req.branch = branch.or(req.branch);
            req.top = top.or(req.top);
            req.width = width.or(req.width);
            req.height = height.or(req.height);
            req.bands = bands.or(req.bands);
            let task = req.validate_task(&limits).map_err(Failure::Input)?;
            let bar = progress_bar();
            let stop = AtomicBool::new(false);
            let pool = pool(threads)?;
            let bytes = draw(&task, format, CLI_MAX_MAP, &pool, &stop, &|p| show(&bar, p));
            bar.finish_and_clear();
            let bytes = bytes.map_err(|failure| match failure {
                MapFailure::Engine(e) => other(e),
                MapFailure::TooManyConfigurations {
                    configurations,
                    max,
                } => Failure::Input(vec![MapFailure::too_many(configurations, max)]),
                MapFailure::Map(e) => Failure::Other(e.to_string()),
            })?;
            std::fs::write(&output, bytes)
                .map_err(|e| Failure::Other(format!("cannot write {}: {e}", output.display())))
        }
        Command::Serve(args) => serve(&args),
        Command::Openapi => {
            print!("{}", crate::http::openapi::to_json());
            Ok(())
        }
        Command::Healthcheck { addr } => healthcheck(addr),
    }
}

/// Runs the command line; the exit status is 0 on success, 2 on bad input,
/// 1 on any other failure.
pub fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(errors)) => {
            eprintln!("graspmap: the scenario is not valid:");
            for e in errors {
                let at = if e.pointer.is_empty() {
                    "(body)"
                } else {
                    e.pointer.as_str()
                };
                eprintln!("  {at}: {}", e.detail);
            }
            ExitCode::from(2)
        }
        Err(Failure::Other(message)) => {
            eprintln!("graspmap: {message}");
            ExitCode::FAILURE
        }
    }
}
