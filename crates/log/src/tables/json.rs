//! A small strict JSON reader over bytes, made for flattening messages fast:
//! it can look at the next value before reading it (so an unwanted field is
//! skipped without converting its numbers), hands out strings without
//! copying when they have no escapes, and parses numbers with the standard
//! library's (correctly rounded) float parser.
//!
//! It accepts exactly RFC 8259 JSON values; anything else is a [`JsonError`]
//! with the byte offset.

use std::borrow::Cow;
use std::fmt;

/// Deepest nesting of arrays and objects a reader follows (the flattener and
/// [`Reader::skip`] each): railvti's messages nest four deep; a damaged or
/// hostile message nested deeper is an error, not a stack overflow.
pub const MAX_DEPTH: usize = 256;

/// What [`JsonError::expected`] says of a value nested too deep.
pub const TOO_DEEP: &str = "at most 256 nested arrays and objects";

/// A syntax error and where it is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JsonError {
    /// Byte offset in the message.
    pub at: usize,
    /// What was expected.
    pub expected: &'static str,
}

impl fmt::Display for JsonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "expected {} at byte {}", self.expected, self.at)
    }
}

impl std::error::Error for JsonError {}

/// The kind of the next value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Next {
    /// `{`
    Object,
    /// `[`
    Array,
    /// A string.
    String,
    /// A number.
    Number,
    /// `true` or `false`.
    Bool,
    /// `null`.
    Null,
}

/// A key whose JSON text is the key itself between quotes (no `\`, `"` or
/// control character), so [`Reader::key_is`] can compare raw bytes. Held as
/// the member's usual text, `"key":`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlainKey(Box<[u8]>);

impl PlainKey {
    /// `key`, if it is written in JSON as itself between quotes.
    pub fn new(key: &str) -> Option<Self> {
        let plain = !key.bytes().any(|c| c == b'\\' || c == b'"' || c < 0x20);
        plain.then(|| Self(format!("\"{key}\":").into_bytes().into()))
    }
}

/// Whether `a` and `b` (of the same length) hold the same bytes: compared a
/// word at a time, the last word overlapping, which beats a call to
/// `memcmp` for keys of a few bytes.
fn same_bytes(a: &[u8], b: &[u8]) -> bool {
    let n = a.len();
    debug_assert_eq!(n, b.len());
    let word = |s: &[u8], at: usize| u64::from_le_bytes(s[at..at + 8].try_into().unwrap_or([0; 8]));
    if n >= 8 {
        let mut at = 0;
        while at + 8 < n {
            if word(a, at) != word(b, at) {
                return false;
            }
            at += 8;
        }
        word(a, n - 8) == word(b, n - 8)
    } else {
        a == b
    }
}

/// A scalar value.
#[derive(Clone, Debug, PartialEq)]
pub enum Scalar<'a> {
    /// `null`
    Null,
    /// `true` / `false`
    Bool(bool),
    /// An integer that fits in i64.
    Int(i64),
    /// Any other number.
    Float(f64),
    /// A string.
    Str(Cow<'a, str>),
}

/// A cursor over one JSON text (UTF-8 checked once, up front).
pub struct Reader<'a> {
    s: &'a str,
    b: &'a [u8],
    i: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `s`.
    pub fn new(s: &'a str) -> Self {
        Self {
            s,
            b: s.as_bytes(),
            i: 0,
        }
    }

    /// A reader of `bytes`, which must be UTF-8.
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Self, JsonError> {
        std::str::from_utf8(bytes)
            .map(Self::new)
            .map_err(|e| JsonError {
                at: e.valid_up_to(),
                expected: "UTF-8 text",
            })
    }

    /// The byte offset.
    pub fn offset(&self) -> usize {
        self.i
    }

    /// The text from `start` to the current offset (both at value boundaries).
    pub fn since(&self, start: usize) -> &'a str {
        self.s.get(start..self.i).unwrap_or_default()
    }

    /// Moves back to `offset` (one returned by [`Reader::offset`]).
    pub fn rewind(&mut self, offset: usize) {
        self.i = offset;
    }

    fn err<T>(&self, expected: &'static str) -> Result<T, JsonError> {
        Err(JsonError {
            at: self.i,
            expected,
        })
    }

    #[inline]
    fn ws(&mut self) {
        while let Some(&c) = self.b.get(self.i) {
            if matches!(c, b' ' | b'\n' | b'\r' | b'\t') {
                self.i += 1;
            } else {
                break;
            }
        }
    }

    /// The kind of the next value (whitespace skipped).
    #[inline]
    pub fn peek(&mut self) -> Result<Next, JsonError> {
        self.ws();
        match self.b.get(self.i) {
            Some(b'{') => Ok(Next::Object),
            Some(b'[') => Ok(Next::Array),
            Some(b'"') => Ok(Next::String),
            Some(b'-' | b'0'..=b'9') => Ok(Next::Number),
            Some(b't' | b'f') => Ok(Next::Bool),
            Some(b'n') => Ok(Next::Null),
            _ => self.err("a value"),
        }
    }

    /// Checks that only whitespace is left.
    pub fn end(&mut self) -> Result<(), JsonError> {
        self.ws();
        if self.i == self.b.len() {
            Ok(())
        } else {
            self.err("the end of the message")
        }
    }

    fn eat(&mut self, c: u8, expected: &'static str) -> Result<(), JsonError> {
        self.ws();
        if self.b.get(self.i) == Some(&c) {
            self.i += 1;
            Ok(())
        } else {
            self.err(expected)
        }
    }

    /// Enters an object (`{`). Then call [`Reader::next_key`] until it gives `None`.
    pub fn begin_object(&mut self) -> Result<(), JsonError> {
        self.eat(b'{', "`{`")?;
        self.ws();
        Ok(())
    }

    /// The next key of the object being read (after its `:`), or `None` at its `}`.
    /// `first` is true for the first call after [`Reader::begin_object`].
    pub fn next_key(&mut self, first: bool) -> Result<Option<Cow<'a, str>>, JsonError> {
        if !self.next_member(first)? {
            return Ok(None);
        }
        self.key().map(Some)
    }

    /// Moves to the next member of the object being read: true at its key,
    /// false past its `}`. Then read the key with [`Reader::key_is`] or
    /// [`Reader::key`]. `first` as for [`Reader::next_key`].
    #[inline]
    pub fn next_member(&mut self, first: bool) -> Result<bool, JsonError> {
        self.ws();
        match self.b.get(self.i) {
            Some(b'}') => {
                self.i += 1;
                Ok(false)
            }
            Some(b',') if !first => {
                self.i += 1;
                self.ws();
                Ok(true)
            }
            _ if first => Ok(true),
            _ => self.err("`,` or `}`"),
        }
    }

    /// Reads the member's key and its `:`.
    pub fn key(&mut self) -> Result<Cow<'a, str>, JsonError> {
        let key = self.string()?;
        self.eat(b':', "`:`")?;
        Ok(key)
    }

    /// If the member's key is `expected`, written without escapes (as
    /// messages of one schema repeat their keys), reads it and its `:` and
    /// returns true; otherwise reads nothing. A fast path for [`Reader::key`]:
    /// one comparison instead of a scan.
    #[inline]
    pub fn key_is(&mut self, expected: &PlainKey) -> bool {
        let e = &expected.0;
        let (b, at) = (self.b, self.i);
        // The usual text, `"key":`, in one comparison.
        if let Some(raw) = b.get(at..at + e.len())
            && same_bytes(raw, e)
        {
            self.i = at + e.len();
            return true;
        }
        // The key with whitespace before its `:` (if a `:` follows right
        // away, the comparison above already said no).
        let quoted = &e[..e.len() - 1];
        if b.get(at + quoted.len()).is_none_or(|&c| c == b':')
            || b.get(at..at + quoted.len()) != Some(quoted)
        {
            return false;
        }
        self.i = at + quoted.len();
        if self.eat(b':', "`:`").is_err() {
            self.i = at;
            return false;
        }
        true
    }

    /// Enters an array (`[`). Then call [`Reader::next_element`] until it gives false.
    pub fn begin_array(&mut self) -> Result<(), JsonError> {
        self.eat(b'[', "`[`")?;
        Ok(())
    }

    /// Whether another element follows (consuming the `,`), false at the `]`.
    pub fn next_element(&mut self, first: bool) -> Result<bool, JsonError> {
        self.ws();
        match self.b.get(self.i) {
            Some(b']') => {
                self.i += 1;
                Ok(false)
            }
            Some(b',') if !first => {
                self.i += 1;
                Ok(true)
            }
            Some(_) if first => Ok(true),
            _ => self.err("`,` or `]`"),
        }
    }

    /// Reads a scalar (not an object or array).
    pub fn scalar(&mut self) -> Result<Scalar<'a>, JsonError> {
        let next = self.peek()?;
        self.scalar_after_peek(next)
    }

    /// Reads the scalar that [`Reader::peek`] just called `next` (whitespace
    /// already skipped).
    #[inline]
    pub fn scalar_after_peek(&mut self, next: Next) -> Result<Scalar<'a>, JsonError> {
        match next {
            Next::String => Ok(Scalar::Str(self.string()?)),
            Next::Number => self.number_here(),
            Next::Bool => {
                if self.b[self.i..].starts_with(b"true") {
                    self.i += 4;
                    Ok(Scalar::Bool(true))
                } else if self.b[self.i..].starts_with(b"false") {
                    self.i += 5;
                    Ok(Scalar::Bool(false))
                } else {
                    self.err("`true` or `false`")
                }
            }
            Next::Null => {
                if self.b[self.i..].starts_with(b"null") {
                    self.i += 4;
                    Ok(Scalar::Null)
                } else {
                    self.err("`null`")
                }
            }
            Next::Object | Next::Array => self.err("a scalar"),
        }
    }

    /// Reads a number. The integer part is checked here, the rest of a float
    /// is read by `fast_float2` in the same pass (JSON's stricter grammar then
    /// only needs the digit after a `.` and after an exponent checked).
    pub fn number(&mut self) -> Result<Scalar<'a>, JsonError> {
        self.ws();
        self.number_here()
    }

    /// [`Reader::number`] with the whitespace already skipped.
    fn number_here(&mut self) -> Result<Scalar<'a>, JsonError> {
        let start = self.i;
        let b = self.b;
        let mut j = self.i;
        if b.get(j) == Some(&b'-') {
            j += 1;
        }
        let int_start = j;
        while b.get(j).is_some_and(u8::is_ascii_digit) {
            j += 1;
        }
        if j == int_start || (b[int_start] == b'0' && j - int_start > 1) {
            self.i = j;
            return self.err("a number");
        }
        match b.get(j) {
            Some(b'.') if !b.get(j + 1).is_some_and(u8::is_ascii_digit) => {
                self.i = j + 1;
                return self.err("a digit after `.`");
            }
            Some(b'.' | b'e' | b'E') => {}
            _ => {
                self.i = j;
                if let Some(i) = integer(&b[start..j]) {
                    return Ok(Scalar::Int(i));
                }
            }
        }
        let (value, len) =
            fast_float2::parse_partial::<f64, _>(&b[start..]).map_err(|_| JsonError {
                at: start,
                expected: "a number",
            })?;
        self.i = start + len;
        if matches!(b.get(self.i), Some(b'e' | b'E')) {
            // `fast_float2` leaves an exponent without digits unread.
            return self.err("a digit in the exponent");
        }
        Ok(Scalar::Float(value))
    }

    /// Reads a string (borrowed when it has no escapes).
    pub fn string(&mut self) -> Result<Cow<'a, str>, JsonError> {
        self.eat(b'"', "`\"`")?;
        let (b, s) = (self.b, self.s);
        let start = self.i;
        let mut j = start;
        // `"` and `\` are ASCII, so every slice below is on char boundaries.
        while let Some(&c) = b.get(j) {
            match c {
                b'"' => {
                    self.i = j + 1;
                    return Ok(Cow::Borrowed(&s[start..j]));
                }
                b'\\' => break,
                0..=0x1f => {
                    self.i = j;
                    return self.err("no control character in a string");
                }
                _ => j += 1,
            }
        }
        // Escapes: decode into an owned string.
        let mut out = String::from(&s[start..j]);
        let mut run = j;
        loop {
            match b.get(j) {
                None => {
                    self.i = j;
                    return self.err("the end of the string");
                }
                Some(b'"') => {
                    out.push_str(&s[run..j]);
                    self.i = j + 1;
                    return Ok(Cow::Owned(out));
                }
                Some(b'\\') => {
                    out.push_str(&s[run..j]);
                    j += 1;
                    let c = match b.get(j) {
                        Some(b'"') => '"',
                        Some(b'\\') => '\\',
                        Some(b'/') => '/',
                        Some(b'b') => '\u{8}',
                        Some(b'f') => '\u{c}',
                        Some(b'n') => '\n',
                        Some(b'r') => '\r',
                        Some(b't') => '\t',
                        Some(b'u') => {
                            let hi = self.hex4(j + 1)?;
                            j += 4;
                            if (0xd800..0xdc00).contains(&hi)
                                && b.get(j + 1) == Some(&b'\\')
                                && b.get(j + 2) == Some(&b'u')
                            {
                                let lo = self.hex4(j + 3)?;
                                if (0xdc00..0xe000).contains(&lo) {
                                    j += 6;
                                    char::from_u32(0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00))
                                        .unwrap_or('\u{fffd}')
                                } else {
                                    '\u{fffd}'
                                }
                            } else {
                                char::from_u32(hi).unwrap_or('\u{fffd}')
                            }
                        }
                        _ => {
                            self.i = j;
                            return self.err("a valid escape");
                        }
                    };
                    out.push(c);
                    j += 1;
                    run = j;
                }
                Some(0..=0x1f) => {
                    self.i = j;
                    return self.err("no control character in a string");
                }
                Some(_) => j += 1,
            }
        }
    }

    fn hex4(&self, at: usize) -> Result<u32, JsonError> {
        let text = self.s.get(at..at + 4).ok_or(JsonError {
            at,
            expected: "4 hex digits",
        })?;
        u32::from_str_radix(text, 16).map_err(|_| JsonError {
            at,
            expected: "4 hex digits",
        })
    }

    /// Skips the next value, checking its syntax.
    pub fn skip(&mut self) -> Result<(), JsonError> {
        let next = self.peek()?;
        self.skip_after_peek(next)
    }

    /// Skips the value that [`Reader::peek`] just called `next`, nested at
    /// most [`MAX_DEPTH`] deep.
    pub fn skip_after_peek(&mut self, next: Next) -> Result<(), JsonError> {
        self.skip_nested(next, 0)
    }

    fn skip_nested(&mut self, next: Next, depth: usize) -> Result<(), JsonError> {
        if matches!(next, Next::Object | Next::Array) && depth >= MAX_DEPTH {
            return self.err(TOO_DEEP);
        }
        match next {
            Next::Object => {
                self.begin_object()?;
                let mut first = true;
                while self.next_key(first)?.is_some() {
                    first = false;
                    let next = self.peek()?;
                    self.skip_nested(next, depth + 1)?;
                }
                Ok(())
            }
            Next::Array => {
                self.begin_array()?;
                let mut first = true;
                while self.next_element(first)? {
                    first = false;
                    let next = self.peek()?;
                    self.skip_nested(next, depth + 1)?;
                }
                Ok(())
            }
            Next::Number => self.skip_number(),
            other => self.scalar_after_peek(other).map(|_| ()),
        }
    }

    /// Skips a number without converting it.
    fn skip_number(&mut self) -> Result<(), JsonError> {
        let start = self.i;
        while self
            .b
            .get(self.i)
            .is_some_and(|c| matches!(c, b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E'))
        {
            self.i += 1;
        }
        if self.i == start {
            self.err("a number")
        } else {
            Ok(())
        }
    }
}

/// The value of an optional `-` and ASCII digits as an `i64`, or `None` if
/// it does not fit (the caller then reads it as a float, like `serde_json`).
fn integer(digits: &[u8]) -> Option<i64> {
    let (negative, digits) = match digits.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, digits),
    };
    let mut value: i64 = 0;
    for &d in digits {
        let d = i64::from(d - b'0');
        value = value.checked_mul(10)?;
        value = if negative {
            value.checked_sub(d)?
        } else {
            value.checked_add(d)?
        };
    }
    Some(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one(text: &str) -> Result<Scalar<'_>, JsonError> {
        let mut r = Reader::new(text);
        let v = r.scalar()?;
        r.end()?;
        Ok(v)
    }

    #[test]
    fn scalars() {
        assert_eq!(one(" 12 "), Ok(Scalar::Int(12)));
        assert_eq!(one("-0.5e-3"), Ok(Scalar::Float(-0.5e-3)));
        assert_eq!(one("1E2"), Ok(Scalar::Float(100.0)));
        assert_eq!(
            one("0.30000000000000004"),
            Ok(Scalar::Float(0.30000000000000004))
        );
        assert_eq!(one("99999999999999999999"), Ok(Scalar::Float(1e20)));
        assert_eq!(one("-9223372036854775808"), Ok(Scalar::Int(i64::MIN)));
        assert_eq!(one("9223372036854775807"), Ok(Scalar::Int(i64::MAX)));
        assert_eq!(
            one("9223372036854775808"),
            Ok(Scalar::Float(9_223_372_036_854_775_808.0))
        );
        assert_eq!(one("-0"), Ok(Scalar::Int(0)));
        assert_eq!(one("true"), Ok(Scalar::Bool(true)));
        assert_eq!(one("null"), Ok(Scalar::Null));
        assert_eq!(
            one(r#""a\"b\u00e9\ud83d\ude00\n""#),
            Ok(Scalar::Str("a\"bé😀\n".into()))
        );
        for bad in [
            "01",
            "1.",
            "-",
            "1e",
            "1e+",
            "1.5E-",
            "-.5",
            "+1",
            "-inf",
            "nan",
            "1.e5",
            "tru",
            "\"abc",
            "\"a\u{1}\"",
            "1 2",
            "\"\\x\"",
            "nul",
        ] {
            assert!(one(bad).is_err(), "{bad} accepted");
        }
    }

    proptest::proptest! {
        /// Every float reads back to the same bits, however it is written.
        #[test]
        fn floats_read_back_exactly(bits in proptest::num::u64::ANY, exp in -30i32..30) {
            let x = f64::from_bits(bits);
            proptest::prop_assume!(x.is_finite());
            let scaled = (x.fract() + f64::from(exp)) * 10f64.powi(exp);
            for v in [x, scaled] {
                for text in [serde_json::to_string(&v).unwrap(), format!("{v:e}"), format!("{v:.20}")] {
                    let expected: f64 = text.parse().unwrap();
                    match one(&text) {
                        Ok(Scalar::Float(read)) => proptest::prop_assert_eq!(read.to_bits(), expected.to_bits(), "{}", text),
                        Ok(Scalar::Int(read)) => proptest::prop_assert_eq!(read as f64, expected, "{}", text),
                        other => proptest::prop_assert!(false, "{} read as {:?}", text, other),
                    }
                }
            }
        }
    }

    #[test]
    fn same_bytes_finds_a_difference_at_any_place() {
        for n in 0..40 {
            let a: Vec<u8> = (0..n as u8).map(|k| b'a' + k % 26).collect();
            assert!(same_bytes(&a, &a.clone()), "{n}");
            for at in 0..n {
                let mut b = a.clone();
                b[at] ^= 1;
                assert!(!same_bytes(&a, &b), "length {n}, difference at {at}");
            }
        }
    }

    #[test]
    fn nesting_deeper_than_the_limit_is_an_error_not_a_stack_overflow() {
        let nested = |n: usize| format!("{}{}", "[".repeat(n), "]".repeat(n));
        assert!(Reader::new(&nested(MAX_DEPTH)).skip().is_ok());
        let deep = nested(100_000);
        let e = Reader::new(&deep).skip().unwrap_err();
        assert_eq!((e.at, e.expected), (MAX_DEPTH, TOO_DEEP));
        let objects = format!("{}1{}", "{\"a\":".repeat(100_000), "}".repeat(100_000));
        assert_eq!(Reader::new(&objects).skip().unwrap_err().expected, TOO_DEEP);
    }

    #[test]
    fn skipping_checks_syntax() {
        let mut r = Reader::new(r#"{"a": [1, {"b": "x\"y"}, [], null], "c": -2.5e3} "#);
        r.skip().unwrap();
        r.end().unwrap();
        for bad in [r#"{"a" 1}"#, "[1,]", "[1 2]", r#"{"a": 1,}"#, r#"{"a": [}"#] {
            let mut r = Reader::new(bad);
            assert!(r.skip().and_then(|_| r.end()).is_err(), "{bad} accepted");
        }
        assert!(Reader::from_bytes(b"\"\xff\"").is_err());
    }

    #[test]
    fn key_is_matches_only_the_same_unescaped_key() {
        let mut r = Reader::new(r#"{"ab": 1, "a\u0062": 2, "a\\b" : 3, "abc": 4}"#);
        r.begin_object().unwrap();
        assert!(r.next_member(true).unwrap());
        let key = |k: &str| PlainKey::new(k).unwrap();
        assert!(!r.key_is(&key("a")), "a prefix is not the key");
        assert!(!r.key_is(&key("abc")));
        assert!(r.key_is(&key("ab")));
        assert_eq!(r.scalar(), Ok(Scalar::Int(1)));
        // The same key written with an escape: no fast match, the slow path decodes it.
        assert!(r.next_member(false).unwrap());
        assert!(!r.key_is(&key("ab")));
        assert_eq!(r.key().as_deref(), Ok("ab"));
        assert_eq!(r.scalar(), Ok(Scalar::Int(2)));
        // A key holding a backslash never takes the fast path (its raw text differs).
        assert!(r.next_member(false).unwrap());
        assert_eq!(PlainKey::new("a\\b"), None);
        assert_eq!(PlainKey::new("a\"b"), None);
        assert_eq!(PlainKey::new("a\nb"), None);
        assert_eq!(r.key().as_deref(), Ok("a\\b"));
        assert_eq!(r.scalar(), Ok(Scalar::Int(3)));
        assert!(r.next_member(false).unwrap());
        assert!(r.key_is(&key("abc")));
        assert_eq!(r.scalar(), Ok(Scalar::Int(4)));
        assert!(!r.next_member(false).unwrap());
        r.end().unwrap();
        // A key without its `:` is not taken either.
        let mut r = Reader::new(r#"{"ab" 1}"#);
        r.begin_object().unwrap();
        assert!(r.next_member(true).unwrap());
        assert!(!r.key_is(&PlainKey::new("ab").unwrap()));
        assert!(r.key().is_err());
    }
}
