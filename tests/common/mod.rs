//! The process harness the test binaries share: the real `graspmap` binary
//! run to completion, or started as `serve` on a loopback port chosen by the
//! system with a scratch store and JSON logs in a file, and waited for until
//! it logs that it serves; a blocking HTTP/1.1 client; every wait a poll for
//! its condition with a deadline, never a fixed sleep.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_graspmap");

/// How long a server may take to start on a loaded machine.
const START: Duration = Duration::from_secs(60);

/// Runs `graspmap args` to completion.
pub fn graspmap(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Polls `ready` every 10 ms until it gives a value; panics naming `what`
/// once `limit` has passed.
pub fn poll<T>(limit: Duration, what: &str, mut ready: impl FnMut() -> Option<T>) -> T {
    let end = Instant::now() + limit;
    loop {
        if let Some(value) = ready() {
            return value;
        }
        assert!(Instant::now() < end, "{what}: not within {limit:?}");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// A scratch directory, removed when dropped.
pub struct Scratch(PathBuf);

impl Scratch {
    /// A new empty directory whose name holds `name`.
    pub fn new(name: &str) -> Self {
        use std::sync::atomic::{AtomicU64, Ordering};
        static N: AtomicU64 = AtomicU64::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("graspmap-{name}-{}-{n}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a scratch directory");
        Self(dir)
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.0
    }

    /// `name` inside it.
    pub fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Waits for `child` to exit, at most `limit`; kills it past that.
pub fn exit_within(child: &mut Child, limit: Duration) -> ExitStatus {
    let end = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().expect("waits") {
            return status;
        }
        if Instant::now() > end {
            let _ = child.kill();
            let _ = child.wait();
            panic!("the process did not exit within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// `graspmap serve` on `db`, on a loopback port 0 with JSON logs at
/// `info`, and with `args`; the environment's access-control settings
/// removed.
pub fn serve_command(db: &Path, args: &[&str]) -> Command {
    let mut command = Command::new(BIN);
    command
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--log-format",
            "json",
            "--db",
        ])
        .arg(db)
        .args(args)
        .env("RUST_LOG", "info")
        .env_remove("GRASPMAP_API_KEYS")
        .env_remove("GRASPMAP_API_KEYS_FILE")
        .env_remove("GRASPMAP_OPEN_ROUTES");
    command
}

/// How a started `serve` turned out.
pub enum Started {
    /// It logged that it serves.
    Serving(Server),
    /// It exited first: its status and its stderr.
    Exited(ExitStatus, String),
}

/// A running `graspmap serve`, its stderr in a log file; killed when
/// dropped if still running (its log printed if the test is failing).
pub struct Server {
    /// The process.
    pub child: Child,
    /// The port it serves on.
    pub port: u16,
    /// Its stderr: JSON log lines.
    pub log: PathBuf,
}

impl Server {
    /// Spawns `command` (a [`serve_command`]) with stderr to `log` and
    /// polls the log until the server serves or the process exits.
    pub fn spawn(mut command: Command, log: PathBuf) -> Started {
        let mut child = command
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("a log file"))
            .spawn()
            .expect("the binary starts");
        let end = Instant::now() + START;
        loop {
            let exited = child.try_wait().expect("waits");
            let text = std::fs::read_to_string(&log).unwrap_or_default();
            let addr = text
                .lines()
                .filter_map(|l| serde_json::from_str::<Value>(l).ok())
                .find(|l| l["fields"]["message"] == "graspmap serving")
                .and_then(|l| l["fields"]["addr"].as_str().map(str::to_owned));
            if let Some(addr) = addr {
                let port = addr.rsplit(':').next().and_then(|p| p.parse().ok());
                return Started::Serving(Self {
                    child,
                    port: port.expect("a port in the log"),
                    log,
                });
            }
            if let Some(status) = exited {
                return Started::Exited(status, text);
            }
            if Instant::now() > end {
                let _ = child.kill();
                let _ = child.wait();
                panic!("the server neither served nor exited within {START:?}: {text}");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// `graspmap serve` on `db` with `args`, logging to `log`; it must
    /// start serving.
    pub fn start(db: &Path, log: PathBuf, args: &[&str]) -> Self {
        Self::started(serve_command(db, args), log)
    }

    /// As [`Server::spawn`]; it must start serving.
    pub fn started(command: Command, log: PathBuf) -> Self {
        match Self::spawn(command, log) {
            Started::Serving(server) => server,
            Started::Exited(status, text) => {
                panic!("the server exited with {status} before serving: {text}")
            }
        }
    }

    /// Its address.
    pub fn addr(&self) -> std::net::SocketAddr {
        std::net::SocketAddr::from(([127, 0, 0, 1], self.port))
    }

    /// Sends SIGTERM.
    pub fn terminate(&self) {
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success(), "SIGTERM was not delivered");
    }

    /// SIGTERM, the exit (within a minute) and then the whole log.
    pub fn stop(mut self) -> (ExitStatus, String) {
        self.terminate();
        let status = exit_within(&mut self.child, Duration::from_secs(60));
        (status, self.log_text())
    }

    /// The log so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// One request on a new connection.
    pub fn call(&self, method: &str, path: &str, body: Option<&str>) -> Reply {
        http(self.port, method, path, body).expect("the server answers")
    }

    /// A gauge or counter of `/metrics` (without labels).
    pub fn metric(&self, name: &str) -> f64 {
        let reply = self.call("GET", "/metrics", None);
        assert_eq!(reply.status, 200);
        let text = String::from_utf8(reply.body).expect("UTF-8 metrics");
        text.lines()
            .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.parse().ok())
            .unwrap_or_else(|| panic!("no {name} in /metrics:\n{text}"))
    }

    /// The job's view, parsed and as bytes.
    pub fn job(&self, id: &str) -> (Value, Vec<u8>) {
        let reply = self.call("GET", &format!("/v1/jobs/{id}"), None);
        assert_eq!(reply.status, 200, "{}", reply.text());
        (reply.json(), reply.body)
    }

    /// Polls the job until `until` holds (within four minutes).
    pub fn job_until(&self, id: &str, until: impl Fn(&Value) -> bool) -> (Value, Vec<u8>) {
        self.job_within(id, Duration::from_secs(240), until)
    }

    /// Polls the job until `until` holds, for at most `limit`.
    pub fn job_within(
        &self,
        id: &str,
        limit: Duration,
        until: impl Fn(&Value) -> bool,
    ) -> (Value, Vec<u8>) {
        let end = Instant::now() + limit;
        loop {
            let (view, body) = self.job(id);
            if until(&view) {
                return (view, body);
            }
            assert!(Instant::now() < end, "job {id} never got there: {view}");
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Submits a job; its id.
    pub fn submit(&self, body: &str) -> String {
        let reply = self.call("POST", "/v1/jobs", Some(body));
        assert_eq!(reply.status, 202, "{}", reply.text());
        reply.json()["id"].as_str().expect("an id").to_owned()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        if std::thread::panicking() {
            eprintln!("server log:\n{}", self.log_text());
        }
    }
}

/// An answer: its status and its body (de-chunked).
pub struct Reply {
    /// The status code.
    pub status: u16,
    /// The body.
    pub body: Vec<u8>,
}

impl Reply {
    /// The body as text.
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }

    /// The body as JSON.
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| panic!("{e}: {}", self.text()))
    }
}

/// Writes one HTTP/1.1 request (`Connection: close`) on `stream`.
pub fn send(
    stream: &mut TcpStream,
    method: &str,
    path: &str,
    body: Option<&str>,
) -> std::io::Result<()> {
    let body = body.unwrap_or("");
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
}

/// One request on a new connection; the whole answer (to the close).
pub fn http(port: u16, method: &str, path: &str, body: Option<&str>) -> std::io::Result<Reply> {
    let mut stream = TcpStream::connect(("127.0.0.1", port))?;
    stream.set_read_timeout(Some(Duration::from_secs(240)))?;
    send(&mut stream, method, path, body)?;
    let mut raw = Vec::new();
    stream.read_to_end(&mut raw)?;
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .ok_or_else(|| std::io::Error::other("no end of headers"))?;
    let head = String::from_utf8_lossy(&raw[..split]).to_ascii_lowercase();
    let status = head
        .split(' ')
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| std::io::Error::other(format!("no status in {head:?}")))?;
    let mut body = raw[split + 4..].to_vec();
    if head.contains("transfer-encoding: chunked") {
        body = dechunk(&body);
    }
    Ok(Reply { status, body })
}

fn dechunk(mut raw: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(eol) = raw.windows(2).position(|w| w == b"\r\n") {
        let size = std::str::from_utf8(&raw[..eol])
            .ok()
            .and_then(|s| usize::from_str_radix(s.trim(), 16).ok())
            .expect("a chunk size");
        if size == 0 {
            break;
        }
        out.extend_from_slice(&raw[eol + 2..eol + 2 + size]);
        raw = &raw[eol + 4 + size..];
    }
    out
}
