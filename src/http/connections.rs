//! The open connections: each served by hyper on a task of its own with
//! its deadlines ([`super::connection`]), at most `max_connections` of them
//! at once. A connection past the cap takes the place of the oldest one
//! that is not answering a request (a client that never finished its head,
//! or a kept-alive one waiting), so slow clients cannot lock the others
//! out; when every open connection is answering a request, the new one is
//! refused at once with a 503. Either is logged (at most a line per
//! [`CAP_LOG_EVERY`]) and counted on `/metrics`.

use std::collections::BTreeMap;
use std::future::Future;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use axum::http::StatusCode;
use axum::Router;
use hyper::server::conn::http1;
use hyper_util::rt::TokioIo;
use tokio::net::TcpStream;
use tokio::sync::watch;
use tokio::time::Instant;

use super::connection::{problem_reply, ConnectionStats, Exchange, Exchanged, Guarded, Timeouts};
use super::problem::Problem;

/// How often, at most, reaching the cap is logged.
pub const CAP_LOG_EVERY: Duration = Duration::from_secs(10);

/// Seconds a client refused at the cap is told to wait (`Retry-After`).
const REFUSED_RETRY_AFTER: u64 = 1;

/// The connection edge's settings (defaults: the rows of the limits table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConnectionSettings {
    /// The header, idle and write timeouts.
    pub timeouts: Timeouts,
    /// Connections open at once, at most.
    pub max_connections: usize,
    /// The largest request head read (request line and headers), bytes.
    pub max_head_bytes: usize,
    /// How long the requests in flight get to finish after a shutdown
    /// signal before their connections are dropped.
    pub shutdown_grace: Duration,
}

/// The open connections by age (accept order), each with its exchange.
type Open = Arc<Mutex<BTreeMap<u64, Arc<Exchange>>>>;

/// Accepts connections within the cap and serves each on its own task.
pub struct Edge {
    settings: ConnectionSettings,
    builder: http1::Builder,
    router: Router,
    stats: Arc<ConnectionStats>,
    stopped: watch::Receiver<bool>,
    open: Open,
    next_id: u64,
    cap_log: CapLog,
}

/// What the cap did since it was last logged.
#[derive(Default)]
struct CapLog {
    last: Option<Instant>,
    evicted: u64,
    refused: u64,
}

impl Edge {
    /// The edge for `router`; its connections stop when `stopped` turns true.
    pub fn new(
        settings: ConnectionSettings,
        router: Router,
        stats: Arc<ConnectionStats>,
        stopped: watch::Receiver<bool>,
    ) -> Self {
        let mut builder = http1::Builder::new();
        // The header timeout is the connection's own (hyper's would also
        // count the wait between requests).
        builder
            .header_read_timeout(None)
            .max_header_size(settings.max_head_bytes);
        Self {
            settings,
            builder,
            router,
            stats,
            stopped,
            open: Arc::default(),
            next_id: 0,
            cap_log: CapLog::default(),
        }
    }

    /// Takes `stream` in, making room at the cap: the task that serves it,
    /// or nothing when it was refused.
    pub fn admit(
        &mut self,
        stream: TcpStream,
    ) -> Option<impl Future<Output = ()> + Send + 'static> {
        self.stats.accepted.fetch_add(1, Ordering::Relaxed);
        let exchange = Arc::new(Exchange::default());
        let at_cap = {
            let mut open = self.open.lock().unwrap_or_else(PoisonError::into_inner);
            let at_cap = open.len() >= self.settings.max_connections;
            if at_cap {
                let idle = open.iter().find(|(_, e)| !e.is_busy()).map(|(&id, _)| id);
                match idle.and_then(|id| open.remove(&id)) {
                    Some(oldest) => {
                        oldest.evict();
                        self.stats.evicted.fetch_add(1, Ordering::Relaxed);
                        self.cap_log.evicted += 1;
                    }
                    None => {
                        drop(open);
                        self.refuse(&stream);
                        return None;
                    }
                }
            }
            open.insert(self.next_id, Arc::clone(&exchange));
            at_cap
        };
        if at_cap {
            self.log_cap();
        }
        let registered = Registered {
            id: self.next_id,
            open: Arc::clone(&self.open),
            stats: Arc::clone(&self.stats),
        };
        self.next_id += 1;
        self.stats.open.fetch_add(1, Ordering::Relaxed);
        let io = TokioIo::new(Guarded::new(
            stream,
            Arc::clone(&exchange),
            self.settings.timeouts,
            Arc::clone(&self.stats),
        ));
        let service = Exchanged::new(self.router.clone(), Arc::clone(&exchange));
        let builder = self.builder.clone();
        let mut stopped = self.stopped.clone();
        Some(async move {
            let _registered = registered;
            let connection = builder.serve_connection(io, service);
            tokio::pin!(connection);
            tokio::select! {
                served = connection.as_mut() => return log_end(served),
                () = exchange.evicted() => return,
                _ = stopped.wait_for(|stop| *stop) => {}
            }
            // Shutting down: a connection without a request in flight
            // closes now; one answering finishes its answer, then closes.
            if !exchange.is_busy() {
                return;
            }
            connection.as_mut().graceful_shutdown();
            log_end(connection.await);
        })
    }

    /// Every open connection is answering a request: a 503 if the socket
    /// takes it at once, and the connection closed.
    fn refuse(&mut self, stream: &TcpStream) {
        self.stats.refused.fetch_add(1, Ordering::Relaxed);
        self.cap_log.refused += 1;
        let mut problem = Problem::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "too-many-connections",
            "Too many connections",
            format!(
                "The service has {} connections open, its limit, each answering a request; retry \
                 in {REFUSED_RETRY_AFTER} s.",
                self.settings.max_connections
            ),
        );
        problem.retry_after = Some(REFUSED_RETRY_AFTER);
        let _ = stream.try_write(&problem_reply(&problem));
        self.log_cap();
    }

    /// Says that the cap is reached, at most once per [`CAP_LOG_EVERY`].
    fn log_cap(&mut self) {
        let now = Instant::now();
        if self
            .cap_log
            .last
            .is_some_and(|last| now < last + CAP_LOG_EVERY)
        {
            return;
        }
        tracing::warn!(
            max_connections = self.settings.max_connections,
            closed_oldest_idle = self.cap_log.evicted,
            refused = self.cap_log.refused,
            "the connection cap is reached: the oldest connections without a request are closed \
             for new ones, and new ones are refused when every connection is answering one"
        );
        self.cap_log = CapLog {
            last: Some(now),
            ..CapLog::default()
        };
    }
}

/// A connection's place among the open ones, given up when its task ends.
struct Registered {
    id: u64,
    open: Open,
    stats: Arc<ConnectionStats>,
}

impl Drop for Registered {
    fn drop(&mut self) {
        self.open
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .remove(&self.id);
        self.stats.open.fetch_sub(1, Ordering::Relaxed);
    }
}

/// A connection that ended with an error (the client went, a deadline
/// passed) is routine: logged at debug.
fn log_end(served: Result<(), hyper::Error>) {
    if let Err(error) = served {
        tracing::debug!(%error, "connection ended");
    }
}
