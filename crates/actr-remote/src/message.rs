//! Messages: requests (`method`, `params`, `id`) and replies (`result`,
//! `error`, `id`), parsed from a frame's text and written with the
//! reference's exact spacing.

use serde_json::Value as Json;

use crate::error::ProtocolError;
use crate::value::ActValue;

/// A parsed message.
#[derive(Clone, Debug, PartialEq)]
pub enum Message {
    /// A request; `id` null makes it a notification (no reply).
    Request {
        method: String,
        /// `params`: an array, or null (no parameters); anything else is
        /// kept for the method's form check to reject.
        params: Json,
        id: Json,
    },
    /// A reply to a request this side sent.
    Reply { id: Json, result: Json, error: Json },
}

impl Message {
    /// Parse a frame. Every message has exactly three members.
    pub fn parse(text: &str) -> Result<Message, ProtocolError> {
        let json: Json =
            serde_json::from_str(text).map_err(|e| ProtocolError::InvalidJson(e.to_string()))?;
        let bad = || ProtocolError::BadShape(abbreviate(text));
        let Json::Object(mut o) = json else {
            return Err(bad());
        };
        if o.len() != 3 {
            return Err(bad());
        }
        if let Some(method) = o.remove("method") {
            let (Some(params), Some(id)) = (o.remove("params"), o.remove("id")) else {
                return Err(bad());
            };
            let Json::String(method) = method else {
                return Err(bad());
            };
            return Ok(Message::Request { method, params, id });
        }
        if let Some(result) = o.remove("result") {
            let (Some(error), Some(id)) = (o.remove("error"), o.remove("id")) else {
                return Err(bad());
            };
            return Ok(Message::Reply { id, result, error });
        }
        Err(bad())
    }

    /// The `id` member of a message that did not parse as a whole, so a
    /// failure reply can still reach the right waiter.
    pub fn salvage_id(text: &str) -> Option<Json> {
        let Ok(Json::Object(o)) = serde_json::from_str::<Json>(text) else {
            return None;
        };
        o.get("id").filter(|id| !id.is_null()).cloned()
    }
}

/// What a client's reply to a call means (section 5.1): a non-null,
/// non-empty result is success (a bare value is one value); anything else
/// is a failure with the error's message.
pub fn reply_outcome(result: &Json, error: &Json) -> Result<Vec<Json>, String> {
    match result {
        Json::Null | Json::Bool(false) => Err(error_message(error)),
        Json::Array(a) if a.is_empty() => Err(error_message(error)),
        Json::Array(a) => Ok(a.clone()),
        v => Ok(vec![v.clone()]),
    }
}

fn error_message(error: &Json) -> String {
    match error.get("message") {
        Some(Json::String(s)) => s.clone(),
        _ => "No error messages received.".into(),
    }
}

fn abbreviate(text: &str) -> String {
    const MAX: usize = 200;
    if text.len() <= MAX {
        return text.to_string();
    }
    let mut end = MAX;
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}...", &text[..end])
}

fn id_text(id: &Json) -> String {
    serde_json::to_string(id).unwrap_or_else(|_| "null".into())
}

/// `{"result": [...], "error": null, "id": ID}`.
pub fn encode_result(id: &Json, values: &[ActValue]) -> String {
    let mut s = String::from("{\"result\": [");
    for (i, v) in values.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        v.write_json(&mut s);
    }
    s.push_str("], \"error\": null, \"id\": ");
    s.push_str(&id_text(id));
    s.push('}');
    s
}

/// `{"result": null, "error": {"message": M}, "id": ID}`; `None` sends a
/// null message, as the reference does for some failures.
pub fn encode_error(id: &Json, message: Option<&str>) -> String {
    let m = match message {
        Some(m) => serde_json::to_string(m).unwrap_or_else(|_| "null".into()),
        None => "null".into(),
    };
    format!(
        "{{\"result\": null, \"error\": {{\"message\": {m}}}, \"id\": {}}}",
        id_text(id)
    )
}

/// `{"method": "evaluate", "params": [...], "id": N}`: a call of a
/// client's command.
pub fn encode_evaluate(params: &[ActValue], id: u64) -> String {
    let mut s = String::from("{\"method\": \"evaluate\", \"params\": ");
    ActValue::List(params.to_vec()).write_json(&mut s);
    s.push_str(&format!(", \"id\": {id}}}"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn parses_requests_and_replies() {
        let m = Message::parse(r#"{"method": "check", "id": 1, "params": ["python-echo0"]}"#);
        assert_eq!(
            m,
            Ok(Message::Request {
                method: "check".into(),
                params: json!(["python-echo0"]),
                id: json!(1)
            })
        );
        let r = Message::parse(r#"{"id": 4, "result": [true], "error": null}"#);
        assert_eq!(
            r,
            Ok(Message::Reply {
                id: json!(4),
                result: json!([true]),
                error: Json::Null
            })
        );
    }

    #[test]
    fn rejects_bad_shapes() {
        for bad in [
            r#"{"method": "check", "params": []}"#,
            r#"{"method": "check", "params": [], "id": 1, "jsonrpc": "2.0"}"#,
            r#"{"a": 1, "b": 2, "c": 3}"#,
            r#"{"method": 5, "params": [], "id": 1}"#,
            r#"[1, 2, 3]"#,
        ] {
            assert!(
                matches!(Message::parse(bad), Err(ProtocolError::BadShape(_))),
                "{bad}"
            );
        }
        assert!(matches!(
            Message::parse("garbage"),
            Err(ProtocolError::InvalidJson(_))
        ));
        assert_eq!(
            Message::salvage_id(r#"{"method": "x", "id": 7}"#),
            Some(json!(7))
        );
    }

    #[test]
    fn writes_the_reference_spacing() {
        assert_eq!(
            encode_result(
                &json!(21),
                &[ActValue::Float(0.5), ActValue::Int(5), ActValue::Nil]
            ),
            r#"{"result": [0.5,5,null], "error": null, "id": 21}"#
        );
        assert_eq!(
            encode_result(
                &json!("abc"),
                &[ActValue::List(vec![ActValue::Str("a".into())])]
            ),
            r#"{"result": [["a"]], "error": null, "id": "abc"}"#
        );
        assert_eq!(
            encode_error(&json!(2.5), Some("boom")),
            r#"{"result": null, "error": {"message": "boom"}, "id": 2.5}"#
        );
        assert_eq!(
            encode_evaluate(
                &[
                    ActValue::Str("echo".into()),
                    ActValue::Name("CHOICE-RT".into()),
                    ActValue::Str("x\n".into())
                ],
                1
            ),
            r#"{"method": "evaluate", "params": ["echo","CHOICE-RT","x\n"], "id": 1}"#
        );
    }

    #[test]
    fn client_reply_outcomes() {
        assert_eq!(
            reply_outcome(&json!([null]), &Json::Null),
            Ok(vec![Json::Null])
        );
        assert_eq!(reply_outcome(&json!(11), &Json::Null), Ok(vec![json!(11)]));
        assert_eq!(
            reply_outcome(&json!([]), &Json::Null),
            Err("No error messages received.".into())
        );
        assert_eq!(
            reply_outcome(&Json::Null, &json!({"message": "boom"})),
            Err("boom".into())
        );
    }
}
