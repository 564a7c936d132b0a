//! A record as it is written: its channel, its publish time and its JSON, the envelope of
//! [`super::schema`] (`record`, `t_ns`, then per kind the verdict or the step) around the
//! message's JSON form ([`crate::json`]).

use serde_json::{json, Value};

use super::schema::Channel;
use super::{Event, Item, Received, What};
use crate::json;

/// An item's channel, its publish time (the message's own stamp for an input) and its JSON.
pub fn encode(item: &Item) -> (Channel, u64, Value) {
    let (channel, publish, body) = fields(item);
    let mut record = json!({"record": item.record, "t_ns": item.t_ns});
    if let (Value::Object(r), Value::Object(b)) = (&mut record, body) {
        r.extend(b);
    }
    (channel, publish, record)
}

/// An item's channel, its publish time and its fields (besides `record` and `t_ns`).
fn fields(item: &Item) -> (Channel, u64, Value) {
    match &item.what {
        What::Input {
            publisher,
            message,
            refused,
        } => {
            let (channel, publish, message) = match message {
                Received::Observation(m) => (
                    Channel::Observation,
                    m.capture_ns,
                    json::observation_json(m),
                ),
                Received::Goal(m) => (Channel::Goal, item.t_ns, json::goal_json(m)),
                Received::Feedback(m) => (Channel::Feedback, m.stamp_ns, json::feedback_json(m)),
            };
            let body = json!({
                "publisher": format!("{publisher:#x}"),
                "accepted": refused.is_none(),
                "refused": refused,
                "message": message,
            });
            (channel, publish, body)
        }
        What::Plan(p) => (
            Channel::Plan,
            item.t_ns,
            json!({"message": json::plan_json(p)}),
        ),
        What::Status(s) => (
            Channel::Status,
            item.t_ns,
            json!({"message": json::status_json(s)}),
        ),
        What::Event(e) => (Channel::Session, item.t_ns, event_json(*e)),
    }
}

/// A step's fields.
pub fn event_json(e: Event) -> Value {
    match e {
        Event::Apply => json!({"event": "apply"}),
        Event::Resume => json!({"event": "resume"}),
        Event::Run => json!({"event": "run"}),
        Event::Finish { cancelled } => json!({"event": "finish", "cancelled": cancelled}),
        Event::Control { alive } => json!({"event": "control", "alive": alive}),
        Event::Expire => json!({"event": "expire"}),
        Event::Restore => json!({"event": "restore"}),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ActionFeedback, FeedbackKind};

    #[test]
    fn a_record_is_the_envelope_around_the_messages_json() {
        let f = ActionFeedback::new(7, 9, 3, 1, FeedbackKind::Failed, 17, 5);
        let item = Item {
            record: 4,
            t_ns: 1_000,
            what: What::Input {
                publisher: 0xab,
                message: Received::Feedback(f),
                refused: Some("feedback for plan 3: no".into()),
            },
        };
        let (channel, publish, r) = encode(&item);
        assert_eq!((channel, publish), (Channel::Feedback, 5));
        assert_eq!(r["record"], 4);
        assert_eq!(r["t_ns"], 1_000);
        assert_eq!(r["publisher"], "0xab");
        assert_eq!(r["accepted"], false);
        assert_eq!(r["refused"], "feedback for plan 3: no");
        assert_eq!(r["message"], json::feedback_json(&f));
        let step = Item {
            record: 5,
            t_ns: 2_000,
            what: What::Event(Event::Finish { cancelled: true }),
        };
        let (channel, _, r) = encode(&step);
        assert_eq!(channel, Channel::Session);
        assert_eq!(
            (&r["event"], &r["cancelled"]),
            (&json!("finish"), &json!(true))
        );
    }
}
