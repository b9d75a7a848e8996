//! A small JSON reader for the documents vigil reads by hand (footprint lists, plans,
//! `vigil synth --json` paths): a value tree that keeps each number as it was written, and
//! errors that give the line and column.
//!
//! It reads RFC 8259 JSON plus the three words Python's `json` module writes for non-finite
//! floats (`NaN`, `Infinity`, `-Infinity`), so that a reader can say "must be a finite number"
//! rather than "malformed". Nesting deeper than [`MAX_DEPTH`] is refused (no recursion
//! without bound); duplicate keys keep the last value, as Python's `json` does.

use std::fmt;

/// Deepest nesting of arrays and objects read.
pub const MAX_DEPTH: usize = 128;

/// A JSON value.
#[derive(Clone, Debug, PartialEq)]
pub enum Json {
    Null,
    Bool(bool),
    /// A number: its value (±∞ past f64's range, NaN for `NaN`) and its text as written.
    Number {
        value: f64,
        text: String,
    },
    String(String),
    Array(Vec<Json>),
    /// Members in the order written (duplicates kept; [`Json::get`] takes the last).
    Object(Vec<(String, Json)>),
}

impl Json {
    /// The member `key` of an object (the last one, if written twice); `None` for a missing key
    /// or a value that is not an object.
    pub fn get(&self, key: &str) -> Option<&Json> {
        match self {
            Json::Object(members) => members.iter().rev().find(|(k, _)| k == key).map(|m| &m.1),
            _ => None,
        }
    }

    /// The value as an error message shows it: `null`, `true`, a number as written, a string
    /// in JSON quotes (at most 40 characters of it), `an array`, `an object`.
    pub fn describe(&self) -> String {
        match self {
            Json::Null => "null".into(),
            Json::Bool(b) => b.to_string(),
            Json::Number { text, .. } => text.clone(),
            Json::String(s) => {
                let mut out = String::from('"');
                for (i, c) in s.chars().enumerate() {
                    if i == 40 {
                        out.push('…');
                        break;
                    }
                    match c {
                        '"' => out.push_str("\\\""),
                        '\\' => out.push_str("\\\\"),
                        '\n' => out.push_str("\\n"),
                        '\t' => out.push_str("\\t"),
                        '\r' => out.push_str("\\r"),
                        c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
                        c => out.push(c),
                    }
                }
                out.push('"');
                out
            }
            Json::Array(_) => "an array".into(),
            Json::Object(_) => "an object".into(),
        }
    }
}

/// Where and why a text is not JSON.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JsonError {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    pub reason: String,
}

impl fmt::Display for JsonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {} column {}: {}",
            self.line, self.column, self.reason
        )
    }
}

impl std::error::Error for JsonError {}

/// Parses `text` as one JSON value (a leading byte-order mark is skipped).
pub fn parse(text: &str) -> Result<Json, JsonError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut p = Parser {
        text,
        bytes: text.as_bytes(),
        pos: 0,
    };
    p.skip_space();
    let value = p.value(0)?;
    p.skip_space();
    if p.pos < p.bytes.len() {
        return Err(p.error_at(p.pos, "extra data after the document"));
    }
    Ok(value)
}

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn error_at(&self, pos: usize, reason: impl Into<String>) -> JsonError {
        let before = &self.text[..floor_char_boundary(self.text, pos)];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        JsonError {
            line,
            column,
            reason: reason.into(),
        }
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.pos).copied()
    }

    fn skip_space(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.pos += 1;
        }
    }

    fn value(&mut self, depth: usize) -> Result<Json, JsonError> {
        match self.peek() {
            Some(b'{') => self.object(depth),
            Some(b'[') => self.array(depth),
            Some(b'"') => self.string().map(Json::String),
            Some(b'-' | b'0'..=b'9') => self.number(),
            Some(b'I') => self.word("Infinity", f64::INFINITY),
            Some(b'N') => self.word("NaN", f64::NAN),
            Some(b't') => self.literal("true", Json::Bool(true)),
            Some(b'f') => self.literal("false", Json::Bool(false)),
            Some(b'n') => self.literal("null", Json::Null),
            _ => Err(self.error_at(self.pos, "expecting a value")),
        }
    }

    fn literal(&mut self, word: &str, value: Json) -> Result<Json, JsonError> {
        if self.bytes[self.pos..].starts_with(word.as_bytes()) {
            self.pos += word.len();
            Ok(value)
        } else {
            Err(self.error_at(self.pos, "expecting a value"))
        }
    }

    fn word(&mut self, word: &str, value: f64) -> Result<Json, JsonError> {
        let start = self.pos;
        self.literal(word, Json::Null)?;
        Ok(Json::Number {
            value,
            text: self.text[start..self.pos].to_string(),
        })
    }

    fn enter(&self, depth: usize) -> Result<usize, JsonError> {
        if depth >= MAX_DEPTH {
            return Err(self.error_at(
                self.pos,
                format!("nested deeper than {MAX_DEPTH} arrays and objects"),
            ));
        }
        Ok(depth + 1)
    }

    fn array(&mut self, depth: usize) -> Result<Json, JsonError> {
        let depth = self.enter(depth)?;
        self.pos += 1;
        let mut items = Vec::new();
        self.skip_space();
        if self.peek() == Some(b']') {
            self.pos += 1;
            return Ok(Json::Array(items));
        }
        loop {
            self.skip_space();
            items.push(self.value(depth)?);
            self.skip_space();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b']') => {
                    self.pos += 1;
                    return Ok(Json::Array(items));
                }
                _ => return Err(self.error_at(self.pos, "expecting ',' or ']'")),
            }
        }
    }

    fn object(&mut self, depth: usize) -> Result<Json, JsonError> {
        let depth = self.enter(depth)?;
        self.pos += 1;
        let mut members = Vec::new();
        self.skip_space();
        if self.peek() == Some(b'}') {
            self.pos += 1;
            return Ok(Json::Object(members));
        }
        loop {
            self.skip_space();
            if self.peek() != Some(b'"') {
                return Err(self.error_at(self.pos, "expecting a property name in double quotes"));
            }
            let key = self.string()?;
            self.skip_space();
            if self.peek() != Some(b':') {
                return Err(self.error_at(self.pos, "expecting ':'"));
            }
            self.pos += 1;
            self.skip_space();
            members.push((key, self.value(depth)?));
            self.skip_space();
            match self.peek() {
                Some(b',') => self.pos += 1,
                Some(b'}') => {
                    self.pos += 1;
                    return Ok(Json::Object(members));
                }
                _ => return Err(self.error_at(self.pos, "expecting ',' or '}'")),
            }
        }
    }

    fn digits(&mut self) -> usize {
        let start = self.pos;
        while matches!(self.peek(), Some(b'0'..=b'9')) {
            self.pos += 1;
        }
        self.pos - start
    }

    fn number(&mut self) -> Result<Json, JsonError> {
        let start = self.pos;
        if self.peek() == Some(b'-') {
            self.pos += 1;
            if self.peek() == Some(b'I') {
                self.literal("Infinity", Json::Null)?;
                return Ok(Json::Number {
                    value: f64::NEG_INFINITY,
                    text: "-Infinity".into(),
                });
            }
        }
        match self.peek() {
            Some(b'0') => self.pos += 1,
            Some(b'1'..=b'9') => {
                self.digits();
            }
            _ => return Err(self.error_at(self.pos, "expecting a digit")),
        }
        if self.peek() == Some(b'.') {
            self.pos += 1;
            if self.digits() == 0 {
                return Err(self.error_at(self.pos, "expecting a digit after '.'"));
            }
        }
        if matches!(self.peek(), Some(b'e' | b'E')) {
            self.pos += 1;
            if matches!(self.peek(), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            if self.digits() == 0 {
                return Err(self.error_at(self.pos, "expecting a digit in the exponent"));
            }
        }
        let text = &self.text[start..self.pos];
        // The grammar above is a subset of what f64's parser takes; out of range gives ±∞.
        let value = text
            .parse::<f64>()
            .map_err(|e| self.error_at(start, format!("bad number: {e}")))?;
        Ok(Json::Number {
            value,
            text: text.to_string(),
        })
    }

    fn hex4(&mut self) -> Result<u32, JsonError> {
        let hex = self
            .bytes
            .get(self.pos..self.pos + 4)
            .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
            .ok_or_else(|| self.error_at(self.pos, "expecting four hex digits after \\u"))?;
        let v = hex
            .iter()
            .fold(0, |v, &h| v * 16 + (h as char).to_digit(16).unwrap_or(0));
        self.pos += 4;
        Ok(v)
    }

    /// A string starting at the opening quote; a lone surrogate escape reads as U+FFFD.
    fn string(&mut self) -> Result<String, JsonError> {
        let start = self.pos;
        self.pos += 1;
        let mut out = String::new();
        loop {
            let run = self.pos;
            while matches!(self.peek(), Some(c) if c != b'"' && c != b'\\' && c >= 0x20) {
                self.pos += 1;
            }
            // The run stops at an ASCII byte or the end, so both ends are char boundaries.
            out.push_str(&self.text[run..self.pos]);
            match self.peek() {
                None => return Err(self.error_at(start, "unterminated string")),
                Some(b'"') => {
                    self.pos += 1;
                    return Ok(out);
                }
                Some(b'\\') => {
                    self.pos += 1;
                    let escape = self.peek();
                    self.pos += 1;
                    match escape {
                        Some(b'"') => out.push('"'),
                        Some(b'\\') => out.push('\\'),
                        Some(b'/') => out.push('/'),
                        Some(b'b') => out.push('\u{8}'),
                        Some(b'f') => out.push('\u{c}'),
                        Some(b'n') => out.push('\n'),
                        Some(b'r') => out.push('\r'),
                        Some(b't') => out.push('\t'),
                        Some(b'u') => {
                            let hi = self.hex4()?;
                            let code = if (0xd800..0xdc00).contains(&hi)
                                && self.bytes[self.pos..].starts_with(b"\\u")
                            {
                                let back = self.pos;
                                self.pos += 2;
                                let lo = self.hex4()?;
                                if (0xdc00..0xe000).contains(&lo) {
                                    0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00)
                                } else {
                                    self.pos = back;
                                    hi
                                }
                            } else {
                                hi
                            };
                            out.push(char::from_u32(code).unwrap_or('\u{fffd}'));
                        }
                        _ => return Err(self.error_at(self.pos - 2, "invalid escape")),
                    }
                }
                Some(_) => {
                    return Err(self.error_at(self.pos, "invalid control character in a string"));
                }
            }
        }
    }
}

/// The largest char boundary of `text` at or before `pos`.
fn floor_char_boundary(text: &str, pos: usize) -> usize {
    let mut p = pos.min(text.len());
    while !text.is_char_boundary(p) {
        p -= 1;
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(text: &str) -> f64 {
        match parse(text).unwrap() {
            Json::Number { value, .. } => value,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn values_and_numbers_as_written() {
        let doc =
            parse(r#" {"a": [1, -2.5e3, true, false, null, "x\u00e9\ud83d\ude00\n"], "a": {}} "#)
                .unwrap();
        assert_eq!(doc.get("a"), Some(&Json::Object(vec![])));
        let Json::Object(members) = &doc else {
            panic!()
        };
        let Json::Array(items) = &members[0].1 else {
            panic!()
        };
        assert_eq!(
            items[1],
            Json::Number {
                value: -2500.0,
                text: "-2.5e3".into()
            }
        );
        assert_eq!(items[5], Json::String("xé😀\n".into()));
        assert_eq!(num("1e400"), f64::INFINITY);
        assert_eq!(num("-Infinity"), f64::NEG_INFINITY);
        assert!(num("NaN").is_nan());
        assert_eq!(num("0.1"), 0.1);
        assert_eq!(
            parse(r#""\ud800x""#).unwrap(),
            Json::String("\u{fffd}x".into())
        );
    }

    #[test]
    fn errors_give_line_and_column() {
        let cases = [
            ("", 1, 1, "expecting a value"),
            ("{\"a\": 1,\n  \"b\" 2}", 2, 7, "expecting ':'"),
            ("[1,\n 2,,]", 2, 4, "expecting a value"),
            ("[1 2]", 1, 4, "expecting ',' or ']'"),
            ("{\"é\": 1 x}", 1, 9, "expecting ',' or '}'"),
            ("{1: 2}", 1, 2, "expecting a property name in double quotes"),
            ("\"abc", 1, 1, "unterminated string"),
            ("\"a\\qb\"", 1, 3, "invalid escape"),
            ("\"a\tb\"", 1, 3, "invalid control character in a string"),
            ("01", 1, 2, "extra data after the document"),
            ("-x", 1, 2, "expecting a digit"),
            ("1.e5", 1, 3, "expecting a digit after '.'"),
            ("1e+", 1, 4, "expecting a digit in the exponent"),
            ("nul", 1, 1, "expecting a value"),
            ("\"\\u12g4\"", 1, 4, "expecting four hex digits after \\u"),
        ];
        for (text, line, column, reason) in cases {
            let e = parse(text).unwrap_err();
            assert_eq!(
                (e.line, e.column, e.reason.as_str()),
                (line, column, reason),
                "{text:?}"
            );
        }
    }

    #[test]
    fn deep_nesting_is_refused_not_overflowed() {
        let deep = "[".repeat(100_000);
        let e = parse(&deep).unwrap_err();
        assert_eq!((e.line, e.column), (1, MAX_DEPTH + 1));
        assert!(e.reason.contains("nested deeper"), "{e}");
        let ok = format!("{}{}", "[".repeat(MAX_DEPTH), "]".repeat(MAX_DEPTH));
        assert!(parse(&ok).is_ok());
    }

    #[test]
    fn describe_shows_values_briefly() {
        let d = |t: &str| parse(t).unwrap().describe();
        assert_eq!(d("null"), "null");
        assert_eq!(d("1.50"), "1.50");
        assert_eq!(d(r#""a\"b""#), r#""a\"b""#);
        assert_eq!(d("[1]"), "an array");
        assert_eq!(d("{}"), "an object");
        assert_eq!(d(&format!("\"{}\"", "x".repeat(50))).chars().count(), 43);
    }
}
