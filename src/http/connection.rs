//! One client connection, as the server sees it: where it is in its
//! exchange ([`Exchange`]), the deadlines that close it when the client
//! stalls, and the answer to a request hyper could not parse.
//!
//! hyper 1 has a header-read timeout but neither an idle nor a write
//! timeout, and answers a request it cannot parse (a bad request line, URI
//! or header) with a bare status and no body. So the socket is wrapped
//! ([`Guarded`]) and the service too ([`Exchanged`]), after Go's
//! `net/http` server: a new connection has the header timeout to send its
//! first request's head; once an answer has been written, the connection
//! has the idle timeout to begin the next request and, from its first byte,
//! the header timeout to finish the head; while a request is being
//! answered, no read deadline applies (the request timeout does), and a
//! write that makes no progress for the write timeout ends the connection
//! (nginx's `send_timeout`). Outside a request hyper writes only its own
//! error answers (`400`, `414`, `431`: `Server::on_error` in hyper's
//! `proto/h1/role.rs`), so whatever it writes then is replaced with the
//! same status as problem+json.

use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::atomic::{AtomicU64, AtomicU8, Ordering};
use std::sync::Arc;
use std::task::{ready, Context, Poll};
use std::time::Duration;

use axum::body::Body;
use axum::http::{Request, Response, StatusCode};
use axum::Router;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::sync::Notify;
use tokio::time::{Instant, Sleep};
use tower::ServiceExt;

use super::problem::Problem;

/// The connection's deadlines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timeouts {
    /// To send a request's head: from the connection's opening, or from
    /// the first byte of a later request.
    pub header: Duration,
    /// To begin the next request once an answer has been written.
    pub idle: Duration,
    /// For a write to make progress (a client that does not read).
    pub write: Duration,
}

/// Counts of what the connection edge did, for `/metrics`.
#[derive(Debug, Default)]
pub struct ConnectionStats {
    /// Connections accepted.
    pub accepted: AtomicU64,
    /// Connections open now.
    pub open: AtomicU64,
    /// Connections closed to make room for a new one at the cap.
    pub evicted: AtomicU64,
    /// Connections refused at the cap (every open one was busy).
    pub refused: AtomicU64,
    /// Connections closed by the header timeout.
    pub header_timeouts: AtomicU64,
    /// Connections closed by the idle timeout.
    pub idle_timeouts: AtomicU64,
    /// Connections closed by the write timeout.
    pub write_timeouts: AtomicU64,
    /// Requests hyper could not parse, answered with a problem.
    pub unparsable: AtomicU64,
}

/// No request is being answered.
const WAITING: u8 = 0;
/// A request was handed to the service and its answer's body is alive.
const BUSY: u8 = 1;
/// The answer's body is done; its last bytes may still be in hyper's buffer.
const DRAINING: u8 = 2;

/// Where a connection is in its exchange, shared by its socket, its
/// service and its answer's body (all polled by the connection's task).
#[derive(Debug, Default)]
pub struct Exchange {
    state: AtomicU8,
    evict: Notify,
}

impl Exchange {
    /// Whether a request is being answered (its answer not yet written).
    pub fn is_busy(&self) -> bool {
        self.state.load(Ordering::Relaxed) != WAITING
    }

    /// Asks the connection's task to close the connection now.
    pub fn evict(&self) {
        self.evict.notify_one();
    }

    /// Completes when [`Exchange::evict`] was called.
    pub async fn evicted(&self) {
        self.evict.notified().await;
    }
}

/// Marks its exchange busy for as long as it lives: it goes into the
/// request's future, then into the answer's body.
struct Busy(Arc<Exchange>);

impl Busy {
    fn begin(exchange: &Arc<Exchange>) -> Self {
        exchange.state.store(BUSY, Ordering::Relaxed);
        Self(Arc::clone(exchange))
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        self.0.state.store(DRAINING, Ordering::Relaxed);
    }
}

/// The router, as the service of one connection: it marks the exchange
/// busy from the request to the end of the answer's body.
#[derive(Clone)]
pub struct Exchanged {
    router: Router,
    exchange: Arc<Exchange>,
}

impl Exchanged {
    /// `router` serving the connection whose exchange is `exchange`.
    pub fn new(router: Router, exchange: Arc<Exchange>) -> Self {
        Self { router, exchange }
    }
}

impl hyper::service::Service<Request<hyper::body::Incoming>> for Exchanged {
    type Response = Response<ExchangeBody>;
    type Error = Infallible;
    type Future = Pin<Box<dyn Future<Output = Result<Self::Response, Infallible>> + Send>>;

    fn call(&self, request: Request<hyper::body::Incoming>) -> Self::Future {
        let busy = Busy::begin(&self.exchange);
        let router = self.router.clone();
        Box::pin(async move {
            let response = router
                .oneshot(request.map(Body::new))
                .await
                .unwrap_or_else(|never| match never {});
            Ok(response.map(|body| ExchangeBody { body, _busy: busy }))
        })
    }
}

/// An answer's body that keeps its exchange busy until it is dropped.
pub struct ExchangeBody {
    body: Body,
    _busy: Busy,
}

impl http_body::Body for ExchangeBody {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
    ) -> Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        Pin::new(&mut self.body).poll_frame(cx)
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        self.body.size_hint()
    }
}

/// What the socket is waiting for, as far as its read deadline goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// A request's head; `started` once a byte of it has arrived.
    Head { started: bool },
    /// The next request, after an answer.
    Idle,
    /// Nothing: a request is being answered.
    Busy,
}

/// The most of hyper's own error answer kept to read its status from.
const OWN_ANSWER_BYTES: usize = 1024;

/// A client's socket with the connection's deadlines, and hyper's own
/// error answers replaced with problem+json.
pub struct Guarded<T> {
    io: T,
    exchange: Arc<Exchange>,
    timeouts: Timeouts,
    stats: Arc<ConnectionStats>,
    phase: Phase,
    read_deadline: Instant,
    read_timer: Pin<Box<Sleep>>,
    write_timer: Pin<Box<Sleep>>,
    write_stalled: bool,
    /// What hyper wrote outside a request (its own error answer).
    own: Vec<u8>,
    /// The problem+json answer written in its place, and how much of it is out.
    reply: Option<(Vec<u8>, usize)>,
}

impl<T> Guarded<T> {
    /// `io`, just accepted: it has the header timeout to send its first head.
    pub fn new(
        io: T,
        exchange: Arc<Exchange>,
        timeouts: Timeouts,
        stats: Arc<ConnectionStats>,
    ) -> Self {
        let read_deadline = Instant::now() + timeouts.header;
        Self {
            io,
            exchange,
            timeouts,
            stats,
            phase: Phase::Head { started: false },
            read_deadline,
            read_timer: Box::pin(tokio::time::sleep_until(read_deadline)),
            write_timer: Box::pin(tokio::time::sleep(timeouts.write)),
            write_stalled: false,
            own: Vec::new(),
            reply: None,
        }
    }

    /// Follows the exchange: busy while a request is answered.
    fn sync(&mut self) {
        if self.exchange.is_busy() {
            self.phase = Phase::Busy;
        }
    }

    fn wait_for(&mut self, phase: Phase, timeout: Duration) {
        self.phase = phase;
        self.read_deadline = Instant::now() + timeout;
        self.read_timer.as_mut().reset(self.read_deadline);
    }

    /// The read deadline has passed: counted, and the error that ends the
    /// connection.
    fn read_timed_out(&self) -> io::Error {
        let (counter, what) = match self.phase {
            Phase::Idle => (&self.stats.idle_timeouts, "idle timeout"),
            _ => (&self.stats.header_timeouts, "header timeout"),
        };
        counter.fetch_add(1, Ordering::Relaxed);
        tracing::debug!("closing a connection: {what}");
        io::Error::new(io::ErrorKind::TimedOut, what)
    }
}

impl<T: AsyncWrite + Unpin> Guarded<T> {
    /// Writes `buf` to the socket, ending the connection when no byte has
    /// gone out for the write timeout.
    fn write_through(&mut self, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        let polled = Pin::new(&mut self.io).poll_write(cx, buf);
        self.stall(cx, polled)
    }

    fn stall(
        &mut self,
        cx: &mut Context<'_>,
        polled: Poll<io::Result<usize>>,
    ) -> Poll<io::Result<usize>> {
        if polled.is_ready() {
            self.write_stalled = false;
            return polled;
        }
        if !self.write_stalled {
            self.write_stalled = true;
            self.write_timer
                .as_mut()
                .reset(Instant::now() + self.timeouts.write);
        }
        if self.write_timer.as_mut().poll(cx).is_ready() {
            self.stats.write_timeouts.fetch_add(1, Ordering::Relaxed);
            tracing::debug!("closing a connection: write timeout (the client does not read)");
            return Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                "write timeout",
            )));
        }
        Poll::Pending
    }

    /// Writes the problem+json answer that replaces hyper's own, if any.
    fn poll_reply(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        if self.reply.is_none() && !self.own.is_empty() {
            self.stats.unparsable.fetch_add(1, Ordering::Relaxed);
            let reply = problem_reply(&unparsable(status_of(&self.own)));
            self.reply = Some((reply, 0));
        }
        while let Some((reply, written)) = self.reply.take() {
            if written == reply.len() {
                self.own.clear();
                break;
            }
            let polled = self.write_through(cx, &reply[written..]);
            match polled {
                Poll::Ready(Ok(n)) => self.reply = Some((reply, written + n)),
                Poll::Ready(Err(e)) => return Poll::Ready(Err(e)),
                Poll::Pending => {
                    self.reply = Some((reply, written));
                    return Poll::Pending;
                }
            }
        }
        Poll::Ready(Ok(()))
    }
}

impl<T: AsyncRead + AsyncWrite + Unpin> AsyncRead for Guarded<T> {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = &mut *self;
        this.sync();
        if this.phase == Phase::Busy {
            return Pin::new(&mut this.io).poll_read(cx, buf);
        }
        if Instant::now() >= this.read_deadline {
            if this.phase == (Phase::Head { started: true }) {
                // Best effort: a 408 if the socket takes it now.
                let reply = problem_reply(&timed_out(this.timeouts.header));
                let _ = Pin::new(&mut this.io).poll_write(cx, &reply);
            }
            return Poll::Ready(Err(this.read_timed_out()));
        }
        let before = buf.filled().len();
        match Pin::new(&mut this.io).poll_read(cx, buf) {
            Poll::Ready(Ok(())) => {
                if buf.filled().len() > before {
                    match this.phase {
                        Phase::Idle => {
                            this.wait_for(Phase::Head { started: true }, this.timeouts.header);
                        }
                        Phase::Head { .. } => this.phase = Phase::Head { started: true },
                        Phase::Busy => {}
                    }
                }
                Poll::Ready(Ok(()))
            }
            Poll::Ready(Err(e)) => Poll::Ready(Err(e)),
            Poll::Pending => {
                if this.read_timer.as_mut().poll(cx).is_ready() {
                    return Poll::Ready(Err(this.read_timed_out()));
                }
                Poll::Pending
            }
        }
    }
}

impl<T: AsyncRead + AsyncWrite + Unpin> AsyncWrite for Guarded<T> {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let this = &mut *self;
        this.sync();
        if this.phase == Phase::Busy {
            return this.write_through(cx, buf);
        }
        // Outside a request hyper writes only its own error answer.
        let room = OWN_ANSWER_BYTES.saturating_sub(this.own.len());
        this.own.extend_from_slice(&buf[..buf.len().min(room)]);
        Poll::Ready(Ok(buf.len()))
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let this = &mut *self;
        this.sync();
        if this.phase == Phase::Busy {
            let polled = Pin::new(&mut this.io).poll_write_vectored(cx, bufs);
            return this.stall(cx, polled);
        }
        let mut n = 0;
        for buf in bufs {
            let room = OWN_ANSWER_BYTES.saturating_sub(this.own.len());
            this.own.extend_from_slice(&buf[..buf.len().min(room)]);
            n += buf.len();
        }
        Poll::Ready(Ok(n))
    }

    fn is_write_vectored(&self) -> bool {
        self.io.is_write_vectored()
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = &mut *self;
        ready!(this.poll_reply(cx))?;
        ready!(Pin::new(&mut this.io).poll_flush(cx))?;
        // An answer whose body is done is out once flushed: the connection
        // waits for its next request.
        let drained = this
            .exchange
            .state
            .compare_exchange(DRAINING, WAITING, Ordering::Relaxed, Ordering::Relaxed)
            .is_ok();
        if drained {
            this.wait_for(Phase::Idle, this.timeouts.idle);
            // hyper may not read again before the client sends: the timer
            // wakes the connection's task when the idle time is up.
            if this.read_timer.as_mut().poll(cx).is_ready() {
                cx.waker().wake_by_ref();
            }
        }
        Poll::Ready(Ok(()))
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = &mut *self;
        ready!(this.poll_reply(cx))?;
        Pin::new(&mut this.io).poll_shutdown(cx)
    }
}

/// The status of hyper's own answer (`HTTP/1.1 400 Bad Request…`); 400
/// when it cannot be read.
fn status_of(own: &[u8]) -> StatusCode {
    own.get(9..12)
        .and_then(|code| StatusCode::from_bytes(code).ok())
        .unwrap_or(StatusCode::BAD_REQUEST)
}

/// The problem for a request hyper could not parse.
fn unparsable(status: StatusCode) -> Problem {
    match status {
        StatusCode::URI_TOO_LONG => Problem::new(
            status,
            "uri-too-long",
            "URI too long",
            "The request's URI is longer than the server reads.",
        ),
        StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE => Problem::new(
            status,
            "headers-too-large",
            "Request headers too large",
            "The request's head is larger than the server reads, or has too many headers.",
        ),
        _ => Problem::new(
            StatusCode::BAD_REQUEST,
            "unparsable-request",
            "Unparsable request",
            "The request is not valid HTTP/1.1: a malformed request line, URI or header (a \
             control character in a header, for one).",
        ),
    }
}

/// The 408 for a head not finished within the header timeout.
fn timed_out(header: Duration) -> Problem {
    Problem::new(
        StatusCode::REQUEST_TIMEOUT,
        "header-timeout",
        "Request header timeout",
        format!(
            "The request's head did not arrive within {} s.",
            header.as_secs_f64()
        ),
    )
}

/// `problem` as a whole HTTP/1.1 answer that closes the connection.
pub fn problem_reply(problem: &Problem) -> Vec<u8> {
    let status = problem.status();
    let body = problem.to_json();
    let mut head = format!(
        "HTTP/1.1 {} {}\r\ncontent-type: {}\r\ncontent-length: {}\r\nconnection: close\r\n",
        status.as_str(),
        status.canonical_reason().unwrap_or(""),
        super::problem::PROBLEM_JSON,
        body.len()
    );
    if let Some(seconds) = problem.retry_after {
        head.push_str(&format!("retry-after: {seconds}\r\n"));
    }
    head.push_str("\r\n");
    let mut reply = head.into_bytes();
    reply.extend_from_slice(&body);
    reply
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hyper_s_own_status_is_read_from_its_status_line() {
        assert_eq!(
            status_of(b"HTTP/1.1 431 Request Header Fields Too Large\r\n"),
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE
        );
        assert_eq!(
            status_of(b"HTTP/1.1 414 URI Too Long\r\n"),
            StatusCode::URI_TOO_LONG
        );
        assert_eq!(status_of(b"HTTP/1.1 4"), StatusCode::BAD_REQUEST);
    }

    #[test]
    fn a_problem_reply_is_a_whole_answer_with_its_length() {
        let reply = problem_reply(&unparsable(StatusCode::BAD_REQUEST));
        let text = String::from_utf8(reply).expect("UTF-8");
        let (head, body) = text.split_once("\r\n\r\n").expect("a head and a body");
        assert!(head.starts_with("HTTP/1.1 400 Bad Request\r\n"), "{head}");
        assert!(head.contains("content-type: application/problem+json"));
        assert!(head.contains(&format!("content-length: {}", body.len())));
        let p: serde_json::Value = serde_json::from_str(body).expect("JSON");
        assert_eq!(p["status"], 400);
        assert_eq!(p["type"], "urn:graspmap:problem:unparsable-request");
    }
}
