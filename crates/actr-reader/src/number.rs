//! Numbers: recognising number tokens by Common Lisp rules, and printing
//! numbers the way a Lisp `print` would.

use std::fmt;

/// A number read from Lisp source.
///
/// Only base-10 tokens (plus `#x`, `#o`, `#b`, `#Nr` integers) are read;
/// complex numbers are not supported.
#[derive(Clone, Debug, PartialEq)]
pub enum Number {
    /// An integer that fits in 64 bits, e.g. `3`, `-2`, `+5`, `3.`.
    Integer(i64),
    /// A ratio in lowest terms with denominator > 1 and the sign on the
    /// numerator, e.g. `1/2`, `-1/3`. (`4/2` reads as `Integer(2)`.)
    Ratio(i64, i64),
    /// A single-float: the default float format (`1.5`, `1.0e3`, `1e3`,
    /// `1.5f0`, `1.5s0`).
    Single(f32),
    /// A double-float (`1.5d0`, `1.5l0`).
    Double(f64),
}

impl Number {
    /// The value as an `f64` (ratios are divided out).
    pub fn as_f64(&self) -> f64 {
        match *self {
            Number::Integer(i) => i as f64,
            Number::Ratio(n, d) => n as f64 / d as f64,
            Number::Single(x) => f64::from(x),
            Number::Double(x) => x,
        }
    }

    /// The value as an `f32` (ratios are divided out).
    pub fn as_f32(&self) -> f32 {
        match *self {
            Number::Integer(i) => i as f32,
            Number::Ratio(..) => self.as_f64() as f32,
            Number::Single(x) => x,
            Number::Double(x) => x as f32,
        }
    }

    /// The value if this is an integer.
    pub fn as_i64(&self) -> Option<i64> {
        match *self {
            Number::Integer(i) => Some(i),
            _ => None,
        }
    }

    /// True for integers and ratios (Lisp `rationalp`).
    pub fn is_rational(&self) -> bool {
        matches!(self, Number::Integer(_) | Number::Ratio(..))
    }

    /// True for single and double floats (Lisp `floatp`).
    pub fn is_float(&self) -> bool {
        matches!(self, Number::Single(_) | Number::Double(_))
    }

    /// Builds the normalised rational `numerator/denominator`: lowest terms,
    /// sign on the numerator, `Integer` when the denominator divides out.
    /// `None` if the denominator is zero or the result does not fit in `i64`.
    pub fn ratio(numerator: i64, denominator: i64) -> Option<Number> {
        if denominator == 0 {
            return None;
        }
        let g = gcd(numerator.unsigned_abs(), denominator.unsigned_abs());
        // g >= 1 because denominator != 0.
        let mut n = i128::from(numerator) / i128::from(g);
        let mut d = i128::from(denominator) / i128::from(g);
        if d < 0 {
            n = -n;
            d = -d;
        }
        let n = i64::try_from(n).ok()?;
        let d = i64::try_from(d).ok()?;
        Some(if d == 1 {
            Number::Integer(n)
        } else {
            Number::Ratio(n, d)
        })
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Outcome of looking at a token as a number.
///
/// `None`: the token does not have number syntax (so it is a symbol).
/// `Some(Err(message))`: number syntax, but the value cannot be represented.
pub(crate) type NumberParse = Option<Result<Number, String>>;

/// Recognises a base-10 number token by Common Lisp rules (CLHS 2.3.1):
///
/// * integer: `[sign] digit+ [.]`
/// * ratio: `[sign] digit+ / digit+`
/// * float: `[sign] digit* . digit+ [exponent]` or
///   `[sign] digit+ [. digit*] exponent`, where exponent is a marker
///   (`e s f d l`, any case) followed by `[sign] digit+`.
///
/// Anything else (`1+`, `-`, `.5.5`, `1-2`) is not a number.
///
/// Floats too large for their format are errors; values too small to
/// represent become zero (or a subnormal), without error.
pub(crate) fn parse_number(token: &str) -> NumberParse {
    let (negative, body) = match token.as_bytes().first()? {
        b'+' => (false, &token[1..]),
        b'-' => (true, &token[1..]),
        _ => (false, token),
    };
    let int_len = count_digits(body);
    let int_digits = &body[..int_len];
    let rest = &body[int_len..];

    if int_len > 0 && (rest.is_empty() || rest == ".") {
        return Some(integer_from_digits(negative, int_digits, 10, token));
    }
    if int_len > 0 {
        if let Some(den) = rest.strip_prefix('/') {
            if den.is_empty() || count_digits(den) != den.len() {
                return None;
            }
            return Some(ratio_from_digits(negative, int_digits, den, token));
        }
    }

    let (frac_digits, after) = match rest.strip_prefix('.') {
        Some(r) => {
            let n = count_digits(r);
            (&r[..n], &r[n..])
        }
        None => ("", rest),
    };
    if int_len == 0 && frac_digits.is_empty() {
        return None;
    }
    let (double, exponent) = if after.is_empty() {
        // No exponent: the `digit* . digit+` form needs fraction digits.
        if frac_digits.is_empty() {
            return None;
        }
        (false, "0")
    } else {
        let mut chars = after.chars();
        let double = match chars.next()? {
            'e' | 'E' | 's' | 'S' | 'f' | 'F' => false,
            'd' | 'D' | 'l' | 'L' => true,
            _ => return None,
        };
        let exp = chars.as_str();
        let digits = exp.strip_prefix(['+', '-']).unwrap_or(exp);
        if digits.is_empty() || count_digits(digits) != digits.len() {
            return None;
        }
        (double, exp)
    };
    let text = format!(
        "{}{}.{}e{}",
        if negative { "-" } else { "" },
        if int_digits.is_empty() {
            "0"
        } else {
            int_digits
        },
        if frac_digits.is_empty() {
            "0"
        } else {
            frac_digits
        },
        exponent
    );
    Some(float_from_text(&text, double, token))
}

fn count_digits(s: &str) -> usize {
    s.bytes().take_while(u8::is_ascii_digit).count()
}

fn float_from_text(text: &str, double: bool, token: &str) -> Result<Number, String> {
    let bad = || format!("{token} is not a valid floating-point number");
    if double {
        let x: f64 = text.parse().map_err(|_| bad())?;
        if x.is_finite() {
            Ok(Number::Double(x))
        } else {
            Err(format!("{token} is too large for a double-float"))
        }
    } else {
        let x: f32 = text.parse().map_err(|_| bad())?;
        if x.is_finite() {
            Ok(Number::Single(x))
        } else {
            Err(format!("{token} is too large for a single-float"))
        }
    }
}

/// Accumulates digits (already validated for `radix`) into an `i128`, failing
/// once the value can no longer fit in an `i64` magnitude.
fn magnitude(digits: &str, radix: u32) -> Option<i128> {
    let mut value: i128 = 0;
    for c in digits.chars() {
        let d = c.to_digit(radix)?;
        value = value * i128::from(radix) + i128::from(d);
        if value > i128::from(i64::MAX) + 1 {
            return None;
        }
    }
    Some(value)
}

fn too_big(token: &str) -> String {
    format!("integer {token} does not fit in 64 bits (-9223372036854775808 to 9223372036854775807)")
}

fn integer_from_digits(
    negative: bool,
    digits: &str,
    radix: u32,
    token: &str,
) -> Result<Number, String> {
    let m = magnitude(digits, radix).ok_or_else(|| too_big(token))?;
    let v = if negative { -m } else { m };
    i64::try_from(v)
        .map(Number::Integer)
        .map_err(|_| too_big(token))
}

fn ratio_from_digits(negative: bool, num: &str, den: &str, token: &str) -> Result<Number, String> {
    let n = magnitude(num, 10).ok_or_else(|| too_big(token))?;
    let d = magnitude(den, 10).ok_or_else(|| too_big(token))?;
    if d == 0 {
        return Err(format!("ratio {token} divides by zero"));
    }
    let n = i64::try_from(if negative { -n } else { n }).map_err(|_| too_big(token))?;
    let d = i64::try_from(d).map_err(|_| too_big(token))?;
    Number::ratio(n, d).ok_or_else(|| too_big(token))
}

/// Reads an integer in `radix` (2..=36) with an optional sign, for `#x`,
/// `#b`, `#o` and `#Nr`. `None` if the token is not such an integer.
pub(crate) fn parse_radix_integer(token: &str, radix: u32) -> NumberParse {
    if !(2..=36).contains(&radix) {
        return None;
    }
    let (negative, digits) = match token.as_bytes().first()? {
        b'+' => (false, &token[1..]),
        b'-' => (true, &token[1..]),
        _ => (false, token),
    };
    if digits.is_empty() || !digits.chars().all(|c| c.is_digit(radix)) {
        return None;
    }
    Some(integer_from_digits(negative, digits, radix, token))
}

impl fmt::Display for Number {
    /// Prints like Lisp `print`: `3`, `1/2`, `0.5`, `1.0e7`, `1.5d0`.
    ///
    /// Floats use the shortest text that reads back to the same value, with
    /// at least one digit after the point. Magnitudes in `[1e-3, 1e7)` (and
    /// zero) use plain notation, others exponent notation, as Lisp does.
    /// Infinities and NaN (which the reader never produces) print as the
    /// unreadable `#<+INF>`, `#<-INF>`, `#<NAN>`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Number::Integer(i) => write!(f, "{i}"),
            Number::Ratio(n, d) => write!(f, "{n}/{d}"),
            Number::Single(x) => {
                let plain = plain_range(f64::from(x));
                write_float(
                    f,
                    f64::from(x),
                    plain,
                    || format!("{x}"),
                    || format!("{x:e}"),
                    None,
                )
            }
            Number::Double(x) => write_float(
                f,
                x,
                plain_range(x),
                || format!("{x}"),
                || format!("{x:e}"),
                Some('d'),
            ),
        }
    }
}

fn plain_range(x: f64) -> bool {
    let a = x.abs();
    a == 0.0 || (1e-3..1e7).contains(&a)
}

fn write_float(
    f: &mut fmt::Formatter<'_>,
    x: f64,
    plain: bool,
    fixed: impl FnOnce() -> String,
    scientific: impl FnOnce() -> String,
    marker: Option<char>,
) -> fmt::Result {
    if x.is_nan() {
        return f.write_str("#<NAN>");
    }
    if x.is_infinite() {
        return f.write_str(if x > 0.0 { "#<+INF>" } else { "#<-INF>" });
    }
    if plain {
        let s = fixed();
        f.write_str(&s)?;
        if !s.contains('.') {
            f.write_str(".0")?;
        }
        if let Some(m) = marker {
            write!(f, "{m}0")?;
        }
        Ok(())
    } else {
        let s = scientific();
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        f.write_str(mantissa)?;
        if !mantissa.contains('.') {
            f.write_str(".0")?;
        }
        write!(f, "{}{exponent}", marker.unwrap_or('e'))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(s: &str) -> Number {
        match parse_number(s) {
            Some(Ok(n)) => n,
            other => panic!("{s}: {other:?}"),
        }
    }

    #[test]
    fn integers() {
        assert_eq!(num("3"), Number::Integer(3));
        assert_eq!(num("-2"), Number::Integer(-2));
        assert_eq!(num("+5"), Number::Integer(5));
        assert_eq!(num("3."), Number::Integer(3));
        assert_eq!(num("-0"), Number::Integer(0));
        assert_eq!(num("9223372036854775807"), Number::Integer(i64::MAX));
        assert_eq!(num("-9223372036854775808"), Number::Integer(i64::MIN));
    }

    #[test]
    fn big_integers_are_errors() {
        for s in [
            "9223372036854775808",
            "-9223372036854775809",
            "123456789012345678901234567890",
            "99999999999999999999/3",
        ] {
            match parse_number(s) {
                Some(Err(m)) => assert!(m.contains("does not fit"), "{m}"),
                other => panic!("{s}: {other:?}"),
            }
        }
    }

    #[test]
    fn ratios() {
        assert_eq!(num("1/2"), Number::Ratio(1, 2));
        assert_eq!(num("4/2"), Number::Integer(2));
        assert_eq!(num("-1/3"), Number::Ratio(-1, 3));
        assert_eq!(num("+6/4"), Number::Ratio(3, 2));
        assert_eq!(num("0/5"), Number::Integer(0));
        assert!(matches!(parse_number("1/0"), Some(Err(_))));
        assert_eq!(Number::ratio(1, -2), Some(Number::Ratio(-1, 2)));
        assert_eq!(Number::ratio(1, 0), None);
        assert_eq!(Number::ratio(i64::MIN, -1), None);
    }

    #[test]
    fn floats() {
        assert_eq!(num(".5"), Number::Single(0.5));
        assert_eq!(num("-.5"), Number::Single(-0.5));
        assert_eq!(num("+.5"), Number::Single(0.5));
        assert_eq!(num("1.5"), Number::Single(1.5));
        assert_eq!(num("1.0e3"), Number::Single(1000.0));
        assert_eq!(num("1e3"), Number::Single(1000.0));
        assert_eq!(num("1.E3"), Number::Single(1000.0));
        assert_eq!(num("1.e-3"), Number::Single(0.001));
        assert_eq!(num("1.5d0"), Number::Double(1.5));
        assert_eq!(num("1.5D2"), Number::Double(150.0));
        assert_eq!(num("1.5l0"), Number::Double(1.5));
        assert_eq!(num("1.5f0"), Number::Single(1.5));
        assert_eq!(num("1.5s0"), Number::Single(1.5));
        assert_eq!(num("2.58"), Number::Single(2.58));
        assert_eq!(num("0.1d0"), Number::Double(0.1));
        assert_eq!(num("1e-99999999999999999999"), Number::Single(0.0));
        assert!(matches!(parse_number("1e39"), Some(Err(_))));
        assert!(matches!(
            parse_number("1e99999999999999999999"),
            Some(Err(_))
        ));
        assert!(matches!(parse_number("1d309"), Some(Err(_))));
    }

    #[test]
    fn not_numbers() {
        for s in [
            "", "+", "-", ".", "..", "1+", "1-", "-.", "+.", ".5.5", "1-2", "1.5.", "1e", "1e+",
            ".e5", "e5", "1/", "/2", "1/2/3", "1/-2", "1.5/2", "1x", "1e5x", "١", "1_000", "0x10",
        ] {
            assert!(parse_number(s).is_none(), "{s} should not be a number");
        }
    }

    #[test]
    fn radix() {
        assert_eq!(
            parse_radix_integer("ff", 16),
            Some(Ok(Number::Integer(255)))
        );
        assert_eq!(
            parse_radix_integer("-101", 2),
            Some(Ok(Number::Integer(-5)))
        );
        assert_eq!(
            parse_radix_integer("zz", 36),
            Some(Ok(Number::Integer(1295)))
        );
        assert_eq!(parse_radix_integer("8", 8), None);
        assert_eq!(parse_radix_integer("-", 8), None);
        assert!(matches!(
            parse_radix_integer("ffffffffffffffffff", 16),
            Some(Err(_))
        ));
    }

    #[test]
    fn conversions() {
        assert_eq!(Number::Ratio(1, 4).as_f64(), 0.25);
        assert_eq!(Number::Ratio(1, 4).as_f32(), 0.25);
        assert_eq!(Number::Integer(3).as_f32(), 3.0);
        assert_eq!(Number::Double(1.5).as_f32(), 1.5);
        assert_eq!(Number::Single(0.1).as_f64(), f64::from(0.1f32));
        assert_eq!(Number::Integer(3).as_i64(), Some(3));
        assert!(Number::Ratio(1, 2).is_rational() && Number::Single(1.0).is_float());
    }

    #[test]
    fn printing() {
        let cases: &[(Number, &str)] = &[
            (Number::Integer(3), "3"),
            (Number::Integer(-42), "-42"),
            (Number::Ratio(-1, 3), "-1/3"),
            (Number::Single(0.5), "0.5"),
            (Number::Single(2.58), "2.58"),
            (Number::Single(1.0439999), "1.0439999"),
            (Number::Single(1.0), "1.0"),
            (Number::Single(-3.0), "-3.0"),
            (Number::Single(0.0), "0.0"),
            (Number::Single(-0.0), "-0.0"),
            (Number::Single(0.001), "0.001"),
            (Number::Single(1234567.0), "1234567.0"),
            (Number::Single(1.0e7), "1.0e7"),
            (Number::Single(1.5e-5), "1.5e-5"),
            (Number::Single(0.1 + 0.2), "0.3"),
            (Number::Double(1.5), "1.5d0"),
            (Number::Double(0.1), "0.1d0"),
            (Number::Double(1.0e10), "1.0d10"),
            (Number::Double(2.5e-7), "2.5d-7"),
            (Number::Single(f32::INFINITY), "#<+INF>"),
            (Number::Double(f64::NAN), "#<NAN>"),
        ];
        for (n, s) in cases {
            assert_eq!(n.to_string(), *s, "{n:?}");
        }
    }

    #[test]
    fn printed_floats_read_back() {
        for x in [
            0.1f32,
            1.0 / 3.0,
            123.456,
            1.0e-10,
            3.4028235e38,
            1.0e-45,
            -7.0e6,
            9999999.0,
        ] {
            let s = Number::Single(x).to_string();
            assert_eq!(num(&s), Number::Single(x), "{s}");
        }
        for x in [0.1f64, 1.0 / 3.0, 1.0e300, 5.0e-324, -1.0e7] {
            let s = Number::Double(x).to_string();
            assert_eq!(num(&s), Number::Double(x), "{s}");
        }
    }
}
