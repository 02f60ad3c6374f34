//! Values: the JSON a client sends, the ACT-R values commands work with,
//! and the JSON the reference sends back (names upper case, nil as null,
//! single-precision floats without an exponent).

use serde_json::Value as Json;

/// An ACT-R value as the remote interface carries it.
#[derive(Clone, Debug, PartialEq)]
pub enum ActValue {
    /// nil: false, null and the empty list alike.
    Nil,
    True,
    Int(i64),
    /// Single precision, as the reference computes times and statistics.
    Float(f32),
    /// A real string (sent as a JSON string as it is).
    Str(String),
    /// A symbol (a chunk, buffer, model name), upper case.
    Name(String),
    /// A keyword, upper case, without its colon.
    Keyword(String),
    List(Vec<ActValue>),
}

impl ActValue {
    /// JSON to ACT-R without name conversion: strings stay strings (the
    /// `params` of scheduled events, the text of a window item).
    pub fn from_json(j: &Json) -> ActValue {
        convert(j, &|s| ActValue::Str(s.to_string()))
    }

    /// JSON to ACT-R where every string is a name or a number
    /// (`string->name`: rules 2 to 4 of the document's section 2.3).
    pub fn names_from_json(j: &Json) -> ActValue {
        convert(j, &string_to_name)
    }

    /// JSON to ACT-R where `'x'` is the string x and other strings are
    /// names (the quote-decoding commands, rule 1 then 2 to 4).
    pub fn string_or_name_from_json(j: &Json) -> ActValue {
        convert(
            j,
            &|s| match s.strip_prefix('\'').and_then(|r| r.strip_suffix('\'')) {
                Some(inner) if s.len() > 1 => ActValue::Str(inner.to_string()),
                _ => string_to_name(s),
            },
        )
    }

    /// Whether this is nil (false, null, empty list).
    pub fn is_nil(&self) -> bool {
        matches!(self, ActValue::Nil) || matches!(self, ActValue::List(l) if l.is_empty())
    }

    /// A number as f64 (integers and floats).
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            ActValue::Int(i) => Some(*i as f64),
            ActValue::Float(f) => Some(f64::from(*f)),
            _ => None,
        }
    }

    /// The text of a string or a name.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            ActValue::Str(s) | ActValue::Name(s) => Some(s),
            _ => None,
        }
    }

    /// Append the value's JSON as the reference writes it: compact.
    pub fn write_json(&self, out: &mut String) {
        match self {
            ActValue::Nil => out.push_str("null"),
            ActValue::True => out.push_str("true"),
            ActValue::Int(i) => out.push_str(&i.to_string()),
            ActValue::Float(f) => write_float(*f, out),
            ActValue::Str(s) => write_string(s, out),
            ActValue::Name(s) => write_string(&s.to_ascii_uppercase(), out),
            ActValue::Keyword(s) => write_string(&format!(":{}", s.to_ascii_uppercase()), out),
            ActValue::List(items) if items.is_empty() => out.push_str("null"),
            ActValue::List(items) => {
                out.push('[');
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    v.write_json(out);
                }
                out.push(']');
            }
        }
    }

    pub fn to_json_text(&self) -> String {
        let mut s = String::new();
        self.write_json(&mut s);
        s
    }
}

fn convert(j: &Json, string: &dyn Fn(&str) -> ActValue) -> ActValue {
    match j {
        Json::Null | Json::Bool(false) => ActValue::Nil,
        Json::Bool(true) => ActValue::True,
        Json::Number(n) => match n.as_i64() {
            Some(i) => ActValue::Int(i),
            None => ActValue::Float(n.as_f64().unwrap_or(0.0) as f32),
        },
        Json::String(s) => string(s),
        Json::Array(a) if a.is_empty() => ActValue::Nil,
        Json::Array(a) => ActValue::List(a.iter().map(|x| convert(x, string)).collect()),
        // An options list: (name value) pairs with keyword names.
        Json::Object(o) => ActValue::List(
            o.iter()
                .map(|(k, v)| {
                    ActValue::List(vec![
                        ActValue::Keyword(k.to_ascii_uppercase()),
                        convert(v, string),
                    ])
                })
                .collect(),
        ),
    }
}

/// `string->name`: a keyword, a number, nil, t or a symbol.
pub fn string_to_name(s: &str) -> ActValue {
    if let Some(k) = s.strip_prefix(':') {
        return ActValue::Keyword(k.to_ascii_uppercase());
    }
    if let Ok(i) = s.parse::<i64>() {
        return ActValue::Int(i);
    }
    if looks_like_float(s) {
        if let Ok(f) = s.parse::<f32>() {
            return ActValue::Float(f);
        }
    }
    match s.to_ascii_uppercase().as_str() {
        "NIL" => ActValue::Nil,
        "T" => ActValue::True,
        up => ActValue::Name(up.to_string()),
    }
}

/// Lisp reads `1.5`, `.5`, `-2e3` as numbers, but not `inf` or `nan`.
fn looks_like_float(s: &str) -> bool {
    let body = s.strip_prefix(['-', '+']).unwrap_or(s);
    body.chars().any(|c| c.is_ascii_digit())
        && body
            .chars()
            .all(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+'))
}

/// Shortest digits that read back as the same `f32`, never an exponent,
/// always a decimal point (`2000.0`, `0.0000001`, `0.738`).
pub fn write_float(f: f32, out: &mut String) {
    if !f.is_finite() {
        out.push_str("null");
        return;
    }
    let s = format!("{f}");
    out.push_str(&s);
    if !s.contains('.') {
        out.push_str(".0");
    }
}

fn write_string(s: &str, out: &mut String) {
    out.push_str(&serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into()));
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn text(v: &ActValue) -> String {
        v.to_json_text()
    }

    #[test]
    fn floats_as_the_reference_prints_them() {
        for (f, s) in [
            (0.738f32, "0.738"),
            (2000.0, "2000.0"),
            (1e-7, "0.0000001"),
            (0.0, "0.0"),
            (0.977_406_1, "0.9774061"),
            (26.84213, "26.84213"),
        ] {
            assert_eq!(text(&ActValue::Float(f)), s);
        }
        // f32 arithmetic as the reference does: 738 ms is 0.738, not 0.73799...
        assert_eq!(text(&ActValue::Float(738.0 / 1000.0)), "0.738");
    }

    #[test]
    fn names_and_strings() {
        assert_eq!(string_to_name("goal"), ActValue::Name("GOAL".into()));
        assert_eq!(string_to_name(":u"), ActValue::Keyword("U".into()));
        assert_eq!(string_to_name("1"), ActValue::Int(1));
        assert_eq!(string_to_name("2.5"), ActValue::Float(2.5));
        assert_eq!(string_to_name("nil"), ActValue::Nil);
        assert_eq!(string_to_name("t"), ActValue::True);
        assert_eq!(string_to_name("inf"), ActValue::Name("INF".into()));
        let q = ActValue::string_or_name_from_json(&json!(["'k'", "k", "'"]));
        assert_eq!(
            q,
            ActValue::List(vec![
                ActValue::Str("k".into()),
                ActValue::Name("K".into()),
                ActValue::Name("'".into())
            ])
        );
    }

    #[test]
    fn json_in() {
        let v = ActValue::from_json(&json!([null, false, [], true, 123456789012i64, 2e3, "x"]));
        assert_eq!(
            v,
            ActValue::List(vec![
                ActValue::Nil,
                ActValue::Nil,
                ActValue::Nil,
                ActValue::True,
                ActValue::Int(123456789012),
                ActValue::Float(2000.0),
                ActValue::Str("x".into()),
            ])
        );
        let o = ActValue::names_from_json(&json!({"Width": 600}));
        assert_eq!(
            o,
            ActValue::List(vec![ActValue::List(vec![
                ActValue::Keyword("WIDTH".into()),
                ActValue::Int(600)
            ])])
        );
    }

    #[test]
    fn json_out() {
        let v = ActValue::List(vec![
            ActValue::Name("goal-chunk0".into()),
            ActValue::Keyword("u".into()),
            ActValue::Str("Letter \"a\"\n".into()),
            ActValue::Nil,
            ActValue::True,
            ActValue::List(vec![]),
        ]);
        assert_eq!(
            text(&v),
            r#"["GOAL-CHUNK0",":U","Letter \"a\"\n",null,true,null]"#
        );
    }
}
