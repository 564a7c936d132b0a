//! A small, strict HTTP/1.1 server on `std::net`: one request per connection (`Connection:
//! close`), a thread per connection, at most [`MAX_CONNECTIONS`] at once. What it refuses:
//!
//! | request | answer |
//! |---|---|
//! | not `METHOD SP target SP HTTP/1.x CRLF`, a header line without `:`, a bad `Content-Length`, a chunked body | 400 |
//! | a request line and headers over [`MAX_HEAD`] bytes | 431 |
//! | a target over [`MAX_TARGET`] bytes | 414 |
//! | a body over [`MAX_BODY`] bytes | 413 |
//! | nothing complete within [`READ_TIMEOUT`] | 408 |
//! | more than [`MAX_CONNECTIONS`] open | 503 |
//!
//! Routing is the [`Handler`]'s.

use std::io::{Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// The request line and headers, at most.
pub const MAX_HEAD: usize = 8 * 1024;
/// The request target, at most.
pub const MAX_TARGET: usize = 2 * 1024;
/// A request body, at most.
pub const MAX_BODY: usize = 16 * 1024;
/// Connections served at once, at most.
pub const MAX_CONNECTIONS: usize = 64;
/// How long a client has to send its request.
pub const READ_TIMEOUT: Duration = Duration::from_secs(5);

/// A request, read and checked.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Request {
    /// `GET`, `POST`, ...
    pub method: String,
    /// The path, without the query.
    pub path: String,
    /// The headers, names in lower case, in order.
    pub headers: Vec<(String, String)>,
    /// The body (`Content-Length` bytes).
    pub body: Vec<u8>,
}

impl Request {
    /// The first header named `name` (lower case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }
}

/// Why a request was refused.
#[derive(Debug, thiserror::Error)]
pub enum HttpError {
    /// Not HTTP/1.x as this server reads it.
    #[error("bad request: {0}")]
    Malformed(String),
    /// Request line and headers too large.
    #[error("request head over {MAX_HEAD} bytes")]
    HeadTooLarge,
    /// Target too long.
    #[error("request target over {MAX_TARGET} bytes")]
    TargetTooLong,
    /// Body too large.
    #[error("request body over {MAX_BODY} bytes")]
    BodyTooLarge,
    /// The client was too slow.
    #[error("request not complete within {READ_TIMEOUT:?}")]
    Timeout,
    /// The connection closed before a request was complete, or failed.
    #[error("connection: {0}")]
    Io(#[from] std::io::Error),
}

impl HttpError {
    /// The status to answer with (`None`: nobody to answer).
    pub fn status(&self) -> Option<u16> {
        match self {
            HttpError::Malformed(_) => Some(400),
            HttpError::HeadTooLarge => Some(431),
            HttpError::TargetTooLong => Some(414),
            HttpError::BodyTooLarge => Some(413),
            HttpError::Timeout => Some(408),
            HttpError::Io(_) => None,
        }
    }
}

fn io_or_timeout(e: std::io::Error) -> HttpError {
    match e.kind() {
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut => HttpError::Timeout,
        _ => HttpError::Io(e),
    }
}

fn is_token(s: &str) -> bool {
    !s.is_empty()
        && s.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"!#$%&'*+-.^_`|~".contains(&b))
}

/// Reads one request from `stream`.
///
/// # Errors
/// [`HttpError`], with the status to answer.
pub fn read_request(stream: &mut impl Read) -> Result<Request, HttpError> {
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 1024];
    let head_end = loop {
        if let Some(i) = buf.windows(4).position(|w| w == b"\r\n\r\n") {
            break i;
        }
        if buf.len() > MAX_HEAD {
            return Err(HttpError::HeadTooLarge);
        }
        let n = stream.read(&mut chunk).map_err(io_or_timeout)?;
        if n == 0 {
            return Err(if buf.is_empty() {
                HttpError::Io(std::io::ErrorKind::UnexpectedEof.into())
            } else {
                HttpError::Malformed("the connection closed inside the head".into())
            });
        }
        buf.extend_from_slice(&chunk[..n]);
    };
    if head_end > MAX_HEAD {
        return Err(HttpError::HeadTooLarge);
    }
    let head = std::str::from_utf8(&buf[..head_end])
        .map_err(|_| HttpError::Malformed("the head is not UTF-8".into()))?;
    let mut lines = head.split("\r\n");
    let line = lines.next().unwrap_or_default();
    let mut parts = line.split(' ');
    let (Some(method), Some(target), Some(version), None) =
        (parts.next(), parts.next(), parts.next(), parts.next())
    else {
        return Err(HttpError::Malformed(format!("request line {line:?}")));
    };
    if !is_token(method) {
        return Err(HttpError::Malformed(format!("method {method:?}")));
    }
    if !matches!(version, "HTTP/1.1" | "HTTP/1.0") {
        return Err(HttpError::Malformed(format!("version {version:?}")));
    }
    if target.len() > MAX_TARGET {
        return Err(HttpError::TargetTooLong);
    }
    if !target.starts_with('/') || target.bytes().any(|b| b <= b' ' || b == 0x7f) {
        return Err(HttpError::Malformed(format!("target {target:?}")));
    }
    let path = target.split(['?', '#']).next().unwrap_or("/").to_string();
    let mut headers = Vec::new();
    for l in lines {
        let Some((name, value)) = l.split_once(':') else {
            return Err(HttpError::Malformed(format!("header line {l:?}")));
        };
        if !is_token(name) {
            return Err(HttpError::Malformed(format!("header name {name:?}")));
        }
        headers.push((name.to_ascii_lowercase(), value.trim().to_string()));
    }
    let mut request = Request {
        method: method.to_string(),
        path,
        headers,
        body: Vec::new(),
    };
    if request.header("transfer-encoding").is_some() {
        return Err(HttpError::Malformed(
            "Transfer-Encoding is not accepted: send Content-Length".into(),
        ));
    }
    let lengths: Vec<&str> = request
        .headers
        .iter()
        .filter(|(n, _)| n == "content-length")
        .map(|(_, v)| v.as_str())
        .collect();
    let length = match lengths.as_slice() {
        [] => 0,
        [one] => one
            .parse::<usize>()
            .map_err(|_| HttpError::Malformed(format!("Content-Length {one:?}")))?,
        _ => return Err(HttpError::Malformed("more than one Content-Length".into())),
    };
    if length > MAX_BODY {
        return Err(HttpError::BodyTooLarge);
    }
    let mut body = buf[head_end + 4..].to_vec();
    if body.len() > length {
        return Err(HttpError::Malformed(
            "more bytes than Content-Length (one request per connection)".into(),
        ));
    }
    let have = body.len();
    body.resize(length, 0);
    stream
        .read_exact(&mut body[have..])
        .map_err(io_or_timeout)?;
    request.body = body;
    Ok(request)
}

/// A response.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Response {
    /// Status code.
    pub status: u16,
    /// `Content-Type`.
    pub content_type: &'static str,
    /// Extra headers.
    pub headers: Vec<(&'static str, String)>,
    /// The body.
    pub body: Vec<u8>,
}

/// The reason phrase of the statuses this server sends.
pub fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        202 => "Accepted",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        413 => "Content Too Large",
        414 => "URI Too Long",
        415 => "Unsupported Media Type",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        502 => "Bad Gateway",
        503 => "Service Unavailable",
        _ => "",
    }
}

impl Response {
    /// A response with `body`.
    pub fn new(status: u16, content_type: &'static str, body: impl Into<Vec<u8>>) -> Response {
        Response {
            status,
            content_type,
            headers: Vec::new(),
            body: body.into(),
        }
    }

    /// `{"error": what}` with `status`.
    pub fn error(status: u16, what: &str) -> Response {
        Response::json(status, &serde_json::json!({"error": what}))
    }

    /// A JSON body.
    pub fn json(status: u16, value: &serde_json::Value) -> Response {
        Response::new(status, "application/json", value.to_string())
    }

    /// With one more header.
    pub fn with(mut self, name: &'static str, value: impl Into<String>) -> Response {
        self.headers.push((name, value.into()));
        self
    }

    /// The status line and headers (ends with the blank line).
    pub fn head(&self, length: Option<usize>) -> String {
        let mut h = format!(
            "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nCache-Control: no-store\r\n\
             X-Content-Type-Options: nosniff\r\nConnection: close\r\n",
            self.status,
            reason(self.status),
            self.content_type
        );
        if let Some(n) = length {
            h.push_str(&format!("Content-Length: {n}\r\n"));
        }
        for (n, v) in &self.headers {
            h.push_str(&format!("{n}: {v}\r\n"));
        }
        h.push_str("\r\n");
        h
    }

    /// Writes the response (without the body for `HEAD`).
    ///
    /// # Errors
    /// The stream's.
    pub fn write_to(&self, out: &mut impl Write, with_body: bool) -> std::io::Result<()> {
        out.write_all(self.head(Some(self.body.len())).as_bytes())?;
        if with_body {
            out.write_all(&self.body)?;
        }
        out.flush()
    }
}

/// What serves the requests the server has read.
pub trait Handler: Send + Sync + 'static {
    /// Answers `request` on `stream` (which it may keep open, for an event stream).
    fn handle(&self, request: Request, stream: TcpStream);
}

/// Serves `listener` with `handler` until the listener fails; every connection on a thread of
/// its own.
pub fn serve(listener: TcpListener, handler: Arc<dyn Handler>) {
    let open = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        let mut stream = match stream {
            Ok(s) => s,
            Err(e) => {
                tracing::warn!("http: accept: {e}");
                continue;
            }
        };
        if open.fetch_add(1, Ordering::SeqCst) >= MAX_CONNECTIONS {
            open.fetch_sub(1, Ordering::SeqCst);
            let _ = Response::error(503, "too many connections").write_to(&mut stream, true);
            continue;
        }
        let (open2, handler) = (open.clone(), handler.clone());
        let spawned = std::thread::Builder::new()
            .name("http".into())
            .spawn(move || {
                connection(stream, handler.as_ref());
                open2.fetch_sub(1, Ordering::SeqCst);
            });
        if let Err(e) = spawned {
            open.fetch_sub(1, Ordering::SeqCst);
            tracing::warn!("http: cannot start a thread: {e}");
        }
    }
}

fn connection(mut stream: TcpStream, handler: &dyn Handler) {
    let _ = stream.set_read_timeout(Some(READ_TIMEOUT));
    let _ = stream.set_write_timeout(Some(READ_TIMEOUT));
    match read_request(&mut stream) {
        Ok(request) => handler.handle(request, stream),
        Err(e) => {
            if let Some(status) = e.status() {
                tracing::debug!("http: refused: {e}");
                let _ = Response::error(status, &e.to_string()).write_to(&mut stream, true);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &[u8]) -> Result<Request, HttpError> {
        read_request(&mut std::io::Cursor::new(s.to_vec()))
    }

    fn status(s: &[u8]) -> Option<u16> {
        read(s).err().and_then(|e| e.status())
    }

    #[test]
    fn reads_a_request() {
        let r = read(b"GET /events?x=1 HTTP/1.1\r\nHost: a\r\nAccept: text/event-stream\r\n\r\n")
            .unwrap();
        assert_eq!((r.method.as_str(), r.path.as_str()), ("GET", "/events"));
        assert_eq!(r.header("accept"), Some("text/event-stream"));
        assert!(r.body.is_empty());
        let p = read(b"POST /api/goal HTTP/1.1\r\nContent-Length: 4\r\n\r\n{\"a\"").unwrap();
        assert_eq!(p.body, b"{\"a\"");
    }

    #[test]
    fn refuses_what_it_should() {
        assert_eq!(status(b"GET / HTTP/1.1 x\r\n\r\n"), Some(400));
        assert_eq!(status(b"GET / HTTP/2\r\n\r\n"), Some(400));
        assert_eq!(status(b"GET nope HTTP/1.1\r\n\r\n"), Some(400));
        assert_eq!(status(b"G(T / HTTP/1.1\r\n\r\n"), Some(400));
        assert_eq!(status(b"GET / HTTP/1.1\r\nno colon\r\n\r\n"), Some(400));
        assert_eq!(
            status(b"POST / HTTP/1.1\r\nContent-Length: x\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\nContent-Length: 1\r\nContent-Length: 2\r\n\r\n"),
            Some(400)
        );
        let big = format!(
            "POST / HTTP/1.1\r\nContent-Length: {}\r\n\r\n",
            MAX_BODY + 1
        );
        assert_eq!(status(big.as_bytes()), Some(413));
        let long = format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(MAX_TARGET));
        assert_eq!(status(long.as_bytes()), Some(414));
        let fat = format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "a".repeat(MAX_HEAD));
        assert_eq!(status(fat.as_bytes()), Some(431));
        // Closed early: a short body, a head cut off, nothing at all.
        assert_eq!(
            status(b"POST / HTTP/1.1\r\nContent-Length: 9\r\n\r\n{}"),
            None
        );
        assert_eq!(status(b"GET / HTTP/1.1\r\nHost"), Some(400));
        assert!(matches!(read(b""), Err(HttpError::Io(_))));
    }

    #[test]
    fn writes_a_response() {
        let mut out = Vec::new();
        Response::error(404, "no such page")
            .with("Allow", "GET")
            .write_to(&mut out, true)
            .unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.starts_with("HTTP/1.1 404 Not Found\r\n"), "{text}");
        assert!(
            text.contains("Content-Length: 24\r\nAllow: GET\r\n\r\n{\"error\":\"no such page\"}"),
            "{text}"
        );
    }
}
