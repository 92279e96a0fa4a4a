//! gzip for the clients that ask for it, never on the async runtime's
//! threads: an answer's body is whole in memory when a handler returns it,
//! so it is compressed in one piece on a blocking thread (at most one per
//! core at a time) while the runtime serves the others.
//!
//! It takes the place of `tower_http::compression::CompressionLayer`, which
//! compresses while hyper polls the body, on the runtime (a 200 MB answer
//! stalled `/healthz` for seconds), and follows its choices: only gzip,
//! when `Accept-Encoding` allows it (q-values honoured), for bodies of at
//! least [`MIN_BYTES`], not for images other than SVG, nor event streams,
//! nor bodies that are already encoded; `Vary: accept-encoding` on what
//! it compresses. A body whose size is not known (a stream) is sent as it is.

use std::io::Write as _;
use std::sync::Arc;

use axum::body::{Body, Bytes};
use axum::extract::{Request, State};
use axum::http::header::{
    HeaderMap, HeaderValue, ACCEPT_ENCODING, CONTENT_ENCODING, CONTENT_LENGTH, CONTENT_TYPE, VARY,
};
use axum::middleware::Next;
use axum::response::Response;
use flate2::write::GzEncoder;
use flate2::Compression;
use http_body::Body as _;
use http_body_util::BodyExt;
use tokio::sync::Semaphore;

use super::state::AppState;

/// Bodies shorter than this are sent as they are (tower-http's default).
pub const MIN_BYTES: u64 = 32;

/// Compresses on blocking threads, at most one per core at a time.
#[derive(Debug)]
pub struct Compressor {
    permits: Arc<Semaphore>,
}

impl Default for Compressor {
    fn default() -> Self {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        Self {
            permits: Arc::new(Semaphore::new(cores)),
        }
    }
}

impl Compressor {
    /// `bytes` gzipped (the default level, as tower-http's), or why not.
    pub async fn gzip(&self, bytes: Bytes) -> std::io::Result<Vec<u8>> {
        let permit = Arc::clone(&self.permits)
            .acquire_owned()
            .await
            .map_err(std::io::Error::other)?;
        tokio::task::spawn_blocking(move || {
            let _permit = permit;
            let mut encoder =
                GzEncoder::new(Vec::with_capacity(bytes.len() / 4), Compression::default());
            encoder.write_all(&bytes)?;
            encoder.finish()
        })
        .await
        .map_err(std::io::Error::other)?
    }
}

/// Middleware: gzips the answer when the client accepts it and it is worth it.
pub async fn gzip(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let wanted = accepts_gzip(request.headers());
    let response = next.run(request).await;
    if !wanted || !compressible(&response) {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let bytes = match body.collect().await {
        Ok(collected) => collected.to_bytes(),
        // The body failed as it was read: nothing left to send.
        Err(error) => {
            tracing::debug!(%error, "an answer's body failed before compression");
            return Response::from_parts(parts, Body::empty());
        }
    };
    match state.compressor.gzip(bytes.clone()).await {
        Ok(compressed) => {
            let headers = &mut parts.headers;
            headers.insert(CONTENT_ENCODING, HeaderValue::from_static("gzip"));
            headers.remove(CONTENT_LENGTH);
            headers.append(VARY, HeaderValue::from_static("accept-encoding"));
            Response::from_parts(parts, Body::from(compressed))
        }
        Err(error) => {
            tracing::warn!(%error, "cannot gzip an answer; sending it as it is");
            Response::from_parts(parts, Body::from(bytes))
        }
    }
}

/// Whether `response` is worth compressing: a body of known size from
/// [`MIN_BYTES`], not yet encoded, not an image (but SVG) nor an event stream.
fn compressible(response: &Response) -> bool {
    let headers = response.headers();
    if headers.contains_key(CONTENT_ENCODING) {
        return false;
    }
    let media = headers
        .get(CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_ascii_lowercase();
    let image = media.starts_with("image/") && !media.starts_with("image/svg+xml");
    if image || media.starts_with("text/event-stream") || media.starts_with("application/grpc") {
        return false;
    }
    response
        .body()
        .size_hint()
        .exact()
        .is_some_and(|n| n >= MIN_BYTES)
}

/// Whether `Accept-Encoding` allows gzip: listed (or `x-gzip`) with a
/// q-value above 0, or `*` above 0 without gzip refused by name.
fn accepts_gzip(headers: &HeaderMap) -> bool {
    let mut named = None;
    let mut any = None;
    for coding in headers
        .get_all(ACCEPT_ENCODING)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
    {
        let mut parts = coding.split(';');
        let name = parts.next().unwrap_or("").trim().to_ascii_lowercase();
        let q = parts
            .filter_map(|p| p.trim().strip_prefix("q="))
            .find_map(|q| q.trim().parse::<f64>().ok())
            .unwrap_or(1.0);
        let accepted = q > 0.0;
        match name.as_str() {
            "gzip" | "x-gzip" => named = Some(named.unwrap_or(false) || accepted),
            "*" => any = Some(accepted),
            _ => {}
        }
    }
    named.or(any).unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accepts(value: &str) -> bool {
        let mut headers = HeaderMap::new();
        headers.insert(
            ACCEPT_ENCODING,
            HeaderValue::from_str(value).expect("a header"),
        );
        accepts_gzip(&headers)
    }

    #[test]
    fn gzip_is_chosen_by_name_or_star_and_refused_by_a_zero_q() {
        assert!(accepts("gzip"));
        assert!(accepts("br, GZIP;q=0.5"));
        assert!(accepts("x-gzip"));
        assert!(accepts("*"));
        assert!(accepts("deflate, *;q=0.1"));
        assert!(!accepts("gzip;q=0"));
        assert!(!accepts("gzip;q=0.0, *"));
        assert!(!accepts("*;q=0"));
        assert!(!accepts("br, deflate"));
        assert!(!accepts("identity"));
        assert!(!accepts_gzip(&HeaderMap::new()));
    }

    #[tokio::test(flavor = "current_thread")]
    async fn the_runtime_thread_runs_other_tasks_while_an_answer_is_gzipped() {
        // A one-thread runtime: a task that counts its turns gets none if
        // the compression runs on this thread.
        let turns = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let counting = Arc::clone(&turns);
        let ticker = tokio::spawn(async move {
            loop {
                counting.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                tokio::task::yield_now().await;
            }
        });
        // 64 MB of JSON-like text that compresses slowly enough to matter.
        let text: Vec<u8> = (0..64_000_000u64)
            .map(|i| b"0123456789.,-e[]"[(i.wrapping_mul(2_654_435_761) >> 7) as usize % 16])
            .collect();
        let compressed = Compressor::default().gzip(Bytes::from(text.clone())).await;
        let seen = turns.load(std::sync::atomic::Ordering::Relaxed);
        ticker.abort();
        let compressed = compressed.expect("gzips");
        let mut decoder = flate2::read::GzDecoder::new(compressed.as_slice());
        let mut back = Vec::new();
        std::io::Read::read_to_end(&mut decoder, &mut back).expect("gunzips");
        assert_eq!(back, text);
        assert!(
            seen > 100,
            "the runtime ran another task {seen} times while compressing"
        );
    }
}
