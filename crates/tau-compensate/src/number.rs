//! Decimal numbers as a program writes them: parsed together with how they were written, and
//! other values printed back the same way (the same decimals, sign, point and exponent style).

use std::io::Write as _;

/// How a number was written: enough to print another value the same way.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub(crate) struct Style {
    /// Digits after the decimal point; in exponent notation, of the normalised mantissa
    /// (one digit before the point), so that as many significant digits are printed as were
    /// written.
    pub decimals: usize,
    /// A decimal point was written (`1.` keeps its point, `1` gets none).
    pub point: bool,
    /// A `+` was written before it.
    pub plus: bool,
    /// The zero before the point was left out (`.5`, `-.5`).
    pub bare_point: bool,
    /// Exponent notation, when it was written so.
    pub exponent: Option<Exponent>,
}

/// How an exponent was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Exponent {
    /// `E` rather than `e`.
    pub upper: bool,
    /// A `+` before a non-negative exponent.
    pub plus: bool,
    /// Digits written, leading zeros included (`e+05`: 2).
    pub digits: usize,
}

/// The value and style of `text`, which must be all number: `[+-]` digits, at most one point,
/// at least one digit, and where `exponent` allows it `[eE][+-]digits`. `None` for anything
/// else, and for values too large for an `f64`.
pub(crate) fn parse(text: &[u8], exponent: bool) -> Option<(f64, Style)> {
    let mut i = 0;
    let mut plus = false;
    if let Some(&c) = text.first()
        && (c == b'+' || c == b'-')
    {
        plus = c == b'+';
        i = 1;
    }
    let int_start = i;
    while i < text.len() && text[i].is_ascii_digit() {
        i += 1;
    }
    let int_digits = &text[int_start..i];
    let mut point = false;
    let mut frac_digits: &[u8] = &[];
    if i < text.len() && text[i] == b'.' {
        point = true;
        i += 1;
        let s = i;
        while i < text.len() && text[i].is_ascii_digit() {
            i += 1;
        }
        frac_digits = &text[s..i];
    }
    if int_digits.is_empty() && frac_digits.is_empty() {
        return None;
    }
    let mut exp = None;
    if exponent && i < text.len() && (text[i] == b'e' || text[i] == b'E') {
        let upper = text[i] == b'E';
        i += 1;
        let mut eplus = false;
        if i < text.len() && (text[i] == b'+' || text[i] == b'-') {
            eplus = text[i] == b'+';
            i += 1;
        }
        let s = i;
        while i < text.len() && text[i].is_ascii_digit() {
            i += 1;
        }
        if i == s {
            return None;
        }
        exp = Some(Exponent {
            upper,
            plus: eplus,
            digits: i - s,
        });
    }
    if i != text.len() {
        return None;
    }
    let value: f64 = std::str::from_utf8(text).ok()?.parse().ok()?;
    if !value.is_finite() {
        return None;
    }
    let decimals = match exp {
        None => frac_digits.len(),
        Some(_) => {
            let significant = int_digits
                .iter()
                .chain(frac_digits)
                .skip_while(|&&d| d == b'0')
                .count();
            if significant == 0 {
                frac_digits.len()
            } else {
                significant - 1
            }
        }
    };
    let style = Style {
        decimals,
        point,
        plus,
        bare_point: point && int_digits.is_empty(),
        exponent: exp,
    };
    Some((value, style))
}

/// Appends `v` to `out` written in `style`, with at least `min_decimals` decimals in fixed
/// notation. Rounding is Rust's: the exact binary value rounded to the nearest printed one. A
/// value that prints as zero gets no minus sign.
pub(crate) fn write(out: &mut Vec<u8>, v: f64, style: &Style, min_decimals: usize) {
    let start = out.len();
    match style.exponent {
        None => {
            let d = style.decimals.max(min_decimals);
            write!(out, "{:.*}", d, v.abs()).expect("a Vec takes every byte");
            if style.bare_point && out[start] == b'0' && out.get(start + 1) == Some(&b'.') {
                out.remove(start);
            }
            if style.point && d == 0 {
                out.push(b'.');
            }
        }
        Some(e) => {
            write!(out, "{:.*e}", style.decimals, v.abs()).expect("a Vec takes every byte");
            let at = start
                + out[start..]
                    .iter()
                    .position(|&c| c == b'e')
                    .expect("`{:e}` writes an `e`");
            let exponent: i32 = std::str::from_utf8(&out[at + 1..])
                .expect("digits")
                .parse()
                .expect("`{:e}` writes an integer exponent");
            out.truncate(at);
            out.push(if e.upper { b'E' } else { b'e' });
            if exponent < 0 {
                out.push(b'-');
            } else if e.plus {
                out.push(b'+');
            }
            write!(out, "{:0width$}", exponent.unsigned_abs(), width = e.digits)
                .expect("a Vec takes every byte");
        }
    }
    let mantissa_end = out[start..]
        .iter()
        .position(|&c| c == b'e' || c == b'E')
        .map_or(out.len(), |p| start + p);
    let nonzero = out[start..mantissa_end]
        .iter()
        .any(|&c| c.is_ascii_digit() && c != b'0');
    if v < 0.0 && nonzero {
        out.insert(start, b'-');
    } else if style.plus {
        out.insert(start, b'+');
    }
}

/// Appends the number for `v` to `out`: the original text when `v` prints as the original's
/// value does (so an unchanged coordinate keeps its bytes), else `v` in the original's style.
/// `scratch` is working space. Returns whether the original was kept.
pub(crate) fn write_replacing(
    out: &mut Vec<u8>,
    scratch: &mut Vec<u8>,
    original: &[u8],
    original_value: f64,
    v: f64,
    style: &Style,
    min_decimals: usize,
) -> bool {
    scratch.clear();
    write(scratch, original_value, style, min_decimals);
    let split = scratch.len();
    write(scratch, v, style, min_decimals);
    let (was, now) = scratch.split_at(split);
    if was == now {
        out.extend_from_slice(original);
        true
    } else {
        out.extend_from_slice(now);
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(text: &str, v: f64) -> String {
        let (_, style) = parse(text.as_bytes(), true).unwrap();
        let mut out = Vec::new();
        write(&mut out, v, &style, 0);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn styles_are_kept() {
        assert_eq!(round("1.500", 2.25), "2.250");
        assert_eq!(round("1", 2.6), "3");
        assert_eq!(round("1.", 2.6), "3.");
        assert_eq!(round(".5", 0.25), ".2");
        assert_eq!(round("-.5", -0.25), "-.2");
        assert_eq!(round(".5", 1.25), "1.2");
        assert_eq!(round("+1.0", 2.0), "+2.0");
        assert_eq!(round("+1.0", -2.0), "-2.0");
        assert_eq!(round("1.000", -0.0001), "0.000");
        assert_eq!(round("1.5e-3", 0.00124), "1.2e-3");
        assert_eq!(round("1.500E+00", 12.5), "1.250E+01");
        assert_eq!(round("15e-4", 0.00126), "1.3e-3");
        assert_eq!(round("1.25e-3", -0.0), "0.00e0");
    }

    #[test]
    fn not_numbers() {
        for t in [
            "", "-", "+", ".", "1.2.3", "1-2", "e3", "1e", "1e+", "x", "1 ", "1e999",
        ] {
            assert!(parse(t.as_bytes(), true).is_none(), "{t}");
        }
        assert!(parse(b"1e3", false).is_none());
        assert_eq!(parse(b"007.50", false).unwrap().0, 7.5);
        assert_eq!(parse(b"-.5", false).unwrap().0, -0.5);
    }

    #[test]
    fn min_decimals_raise_the_precision() {
        let (_, style) = parse(b"10", false).unwrap();
        let mut out = Vec::new();
        write(&mut out, 10.00042, &style, 3);
        assert_eq!(out, b"10.000");
    }

    #[test]
    fn an_unchanged_value_keeps_its_bytes() {
        let (v, style) = parse(b"+010.50", false).unwrap();
        let (mut out, mut scratch) = (Vec::new(), Vec::new());
        assert!(write_replacing(
            &mut out,
            &mut scratch,
            b"+010.50",
            v,
            10.504,
            &style,
            0
        ));
        assert_eq!(out, b"+010.50");
        out.clear();
        assert!(!write_replacing(
            &mut out,
            &mut scratch,
            b"+010.50",
            v,
            10.506,
            &style,
            0
        ));
        assert_eq!(out, b"+10.51");
    }
}
