//! The page's live updates: a server-sent event stream (`GET /events`). Each event is
//! `event: robot` with one robot's card as JSON ([`super::fleet::Fleet::card`]): every card at
//! once, then each card again whenever it changes. A comment line every
//! [`KEEPALIVE`] shows a dead client, which ends the stream.

use std::collections::HashMap;
use std::io::Write;
use std::net::TcpStream;
use std::time::Duration;

use super::http::Response;
use super::hub::Hub;

/// How often an idle stream sends a comment.
pub const KEEPALIVE: Duration = Duration::from_secs(10);

/// One event, as written on the stream.
pub fn event(card: &serde_json::Value) -> String {
    // serde_json writes no raw newline: one `data:` line.
    format!("event: robot\ndata: {card}\n\n")
}

/// Streams the fleet's changes on `stream` until the client goes.
pub fn stream(hub: &Hub, mut stream: TcpStream) {
    let head = Response::new(200, "text/event-stream", Vec::new()).head(None);
    if stream.write_all(head.as_bytes()).is_err() {
        return;
    }
    // Writes block the stream alone; a client that reads nothing for a while is dropped.
    let _ = stream.set_write_timeout(Some(KEEPALIVE));
    let mut sent = HashMap::new();
    let mut seen = hub.version();
    let mut first = true;
    loop {
        let cards = hub.cards_since(&mut sent);
        let mut out = String::new();
        if first {
            out.push_str("retry: 1000\n\n");
            first = false;
        }
        for c in &cards {
            out.push_str(&event(c));
        }
        if out.is_empty() {
            out.push_str(": idle\n\n");
        }
        if stream
            .write_all(out.as_bytes())
            .and_then(|()| stream.flush())
            .is_err()
        {
            return;
        }
        seen = hub.wait_past(seen, KEEPALIVE);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_data_line_per_event() {
        let e = event(&serde_json::json!({"name": "r1", "what": "a\nb"}));
        assert_eq!(e.matches('\n').count(), 3, "{e}");
        assert!(e.starts_with("event: robot\ndata: {"));
    }
}
