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
    let value = match exp {
        // Clinger's fast path: an integer below 2^53 divided by an exact power of ten is one
        // correctly rounded operation, so it is the value `str::parse` gives.
        None if int_digits.len() + frac_digits.len() <= 15 => {
            let mantissa = int_digits
                .iter()
                .chain(frac_digits)
                .fold(0u64, |m, d| m * 10 + u64::from(d - b'0'));
            let v = mantissa as f64 / POW10[frac_digits.len()];
            if text[0] == b'-' { -v } else { v }
        }
        _ => {
            let v: f64 = std::str::from_utf8(text).ok()?.parse().ok()?;
            if !v.is_finite() {
                return None;
            }
            v
        }
    };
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

/// The exact powers of ten a double holds.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `v` rounded to `d` decimals as `{:.d}` prints it, as (minus sign shown, the digits as one
/// integer), where that can be had without formatting: `m = |v| 10^d` is then below 2^40, so
/// its rounding error (at most 2^-13) cannot move it across the half between two integers
/// unless it lies within 1e-3 of one, which is left to the formatter.
fn fixed_digits(v: f64, d: usize) -> Option<(bool, u64)> {
    // 10^d must also fit the u64 the digits are split with.
    if d > 15 {
        return None;
    }
    let m = v.abs() * POW10[d];
    if m.is_nan() || m >= (1u64 << 40) as f64 {
        return None;
    }
    let floor = m.floor();
    let frac = m - floor;
    if (frac - 0.5).abs() < 1e-3 {
        return None;
    }
    let k = floor as u64 + u64::from(frac > 0.5);
    Some((v < 0.0 && k != 0, k))
}

/// Appends the decimal digits of `n`, at least `width` of them (zeros in front).
fn push_digits(out: &mut Vec<u8>, mut n: u64, width: usize) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    while n > 0 || buf.len() - i < width.max(1) {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
    }
    out.extend_from_slice(&buf[i..]);
}

/// Appends `v` to `out` written in `style`, with at least `min_decimals` decimals in fixed
/// notation, and returns the value of what was written. Rounding is Rust's: the exact binary
/// value rounded to the nearest printed one. A value that prints as zero gets no minus sign.
pub(crate) fn write(out: &mut Vec<u8>, v: f64, style: &Style, min_decimals: usize) -> f64 {
    let start = out.len();
    if style.exponent.is_none() {
        let d = style.decimals.max(min_decimals);
        if let Some((negative, k)) = fixed_digits(v, d) {
            if negative {
                out.push(b'-');
            } else if style.plus {
                out.push(b'+');
            }
            let unit = 10u64.pow(d as u32);
            let (int, frac) = (k / unit, k % unit);
            if !(style.bare_point && int == 0 && d > 0) {
                push_digits(out, int, 1);
            }
            if d > 0 {
                out.push(b'.');
                push_digits(out, frac, d);
            } else if style.point {
                out.push(b'.');
            }
            let value = k as f64 / POW10[d];
            return if negative { -value } else { value };
        }
    }
    write_formatted(out, v, style, min_decimals);
    parse(&out[start..], style.exponent.is_some())
        .expect("a written number reads")
        .0
}

/// [`write`] through Rust's formatter: every value and style.
fn write_formatted(out: &mut Vec<u8>, v: f64, style: &Style, min_decimals: usize) {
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

/// Whether `a` and `b` print the same in `style` with at least `min_decimals` decimals.
pub(crate) fn prints_same(
    scratch: &mut Vec<u8>,
    a: f64,
    b: f64,
    style: &Style,
    min_decimals: usize,
) -> bool {
    if style.exponent.is_none() {
        let d = style.decimals.max(min_decimals);
        if let (Some(x), Some(y)) = (fixed_digits(a, d), fixed_digits(b, d)) {
            return x == y;
        }
    }
    scratch.clear();
    write_formatted(scratch, a, style, min_decimals);
    let split = scratch.len();
    write_formatted(scratch, b, style, min_decimals);
    scratch[..split] == scratch[split..]
}

/// Appends the number for `v` to `out`: the original text when `v` prints as the original's
/// value does (so an unchanged coordinate keeps its bytes), else `v` in the original's style.
/// Returns the value of what was written.
pub(crate) fn write_replacing(
    out: &mut Vec<u8>,
    scratch: &mut Vec<u8>,
    original: &[u8],
    original_value: f64,
    v: f64,
    style: &Style,
    min_decimals: usize,
) -> f64 {
    if prints_same(scratch, original_value, v, style, min_decimals) {
        out.extend_from_slice(original);
        original_value
    } else {
        write(out, v, style, min_decimals)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(text: &str, v: f64) -> String {
        let (_, style) = parse(text.as_bytes(), true).unwrap();
        let mut out = Vec::new();
        let printed = write(&mut out, v, &style, 0);
        let mut slow = Vec::new();
        write_formatted(&mut slow, v, &style, 0);
        assert_eq!(out, slow, "{text} {v}");
        assert_eq!(printed, parse(&out, true).unwrap().0);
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
        // Many decimals go to the formatter.
        assert_eq!(
            round("0.00000000000000000001", 1.5e-19),
            "0.00000000000000000015"
        );
        assert_eq!(round("0.0000000000000001", 2e-16), "0.0000000000000002");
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

    /// The fast paths give what `str::parse` and `{:.d}` give, ties and large values
    /// included (those go to the formatter).
    #[test]
    fn the_fast_paths_agree_with_the_standard_library() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..200_000 {
            let r = next();
            let d = (r % 8) as usize;
            let scale = [1e-3, 1.0, 1e3, 1e6, 1e12][(r >> 8) as usize % 5];
            let v = ((next() >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale;
            // Exact ties at d decimals too: k + 1/2 over 10^d.
            let v = if r >> 20 & 7 == 0 {
                ((v * 1e3).round() + 0.5) / 10f64.powi(d as i32)
            } else {
                v
            };
            let style = Style {
                decimals: d,
                point: d > 0,
                ..Style::default()
            };
            let (mut fast, mut slow) = (Vec::new(), Vec::new());
            write(&mut fast, v, &style, 0);
            write_formatted(&mut slow, v, &style, 0);
            assert_eq!(fast, slow, "{v} at {d}");
            let text = std::str::from_utf8(&fast).unwrap();
            assert_eq!(
                parse(&fast, false).unwrap().0,
                text.parse::<f64>().unwrap(),
                "{text}"
            );
        }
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
        let kept = write_replacing(&mut out, &mut scratch, b"+010.50", v, 10.504, &style, 0);
        assert_eq!((out.as_slice(), kept), (&b"+010.50"[..], 10.5));
        out.clear();
        let new = write_replacing(&mut out, &mut scratch, b"+010.50", v, 10.506, &style, 0);
        assert_eq!((out.as_slice(), new), (&b"+10.51"[..], 10.51));
    }
}
