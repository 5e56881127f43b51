//! Numbers as telemetry text: the shortest decimal that reads back to the same f64, written
//! without an exponent (exactly what Rust's `{}` prints), but with `0` for −0 and faster, through
//! `zmij`'s shortest digits.

/// Appends `v` to `out`: `0.009`, `250`, `-1.5`, `0.0000001`, `NaN`, `inf`; −0 is written `0`.
pub fn push(out: &mut Vec<u8>, v: f64) {
    if v == 0.0 {
        out.push(b'0');
        return;
    }
    if !v.is_finite() {
        out.extend_from_slice(if v.is_nan() {
            b"NaN"
        } else if v > 0.0 {
            b"inf"
        } else {
            b"-inf"
        });
        return;
    }
    let mut buffer = zmij::Buffer::new();
    let text = buffer.format_finite(v).as_bytes();
    // `zmij` writes `d.ddd` for decimal exponents −5 to 15 and `d.ddde±x` outside: within
    // [1e-5, 1e15) there is surely no exponent (the shortest digits round up to 1e15 at most);
    // elsewhere an exponent, if any, is `e` and at most four characters after it (`e-308`).
    let magnitude = v.abs();
    let plain = (1e-5..1e15).contains(&magnitude) || !text.iter().rev().take(5).any(|&c| c == b'e');
    if plain {
        // Plain `d.ddd` (decimal exponents −5 to 15): Rust writes the same, without a `.0`.
        let body = text.strip_suffix(b".0").unwrap_or(text);
        if may_tie(v) && exact_digits(v).is_some_and(|d| d == significant(body) + 1) {
            let _ = std::io::Write::write_fmt(out, format_args!("{v}"));
        } else {
            out.extend_from_slice(body);
        }
        return;
    }
    let (negative, text) = match text.split_first() {
        Some((b'-', rest)) => (true, rest),
        _ => (false, text),
    };
    // Otherwise `d.ddde±x`: split mantissa and exponent, and write it out in full.
    let (mantissa, exponent) = match text.iter().position(|&c| c == b'e') {
        Some(i) => (&text[..i], parse_exponent(&text[i + 1..])),
        None => (text, 0),
    };
    let point = mantissa
        .iter()
        .position(|&c| c == b'.')
        .unwrap_or(mantissa.len());
    // At most 17 significant digits plus the zeros of `0.000ddd`.
    let mut storage = [0u8; 32];
    let mut len = 0;
    for &c in mantissa.iter().filter(|&&c| c != b'.') {
        storage[len] = c;
        len += 1;
    }
    // The value is 0.d1d2… × 10^decimal_point.
    let mut decimal_point = point as i32 + exponent;
    let leading = storage[..len].iter().take_while(|&&c| c == b'0').count();
    decimal_point -= leading as i32;
    let mut digits = &storage[leading..len];
    while let [rest @ .., b'0'] = digits {
        digits = rest;
    }
    // A double can sit exactly halfway between two shortest decimals: `zmij` then rounds to
    // even and Rust's `{}` up. That needs an exact value of one digit more than the shortest (a rare
    // short binary fraction, [`may_tie`]), and both neighbours within half an ulp, which takes
    // 16 digits or more (10^n > 2^52); those few go through Rust's own formatter, which is
    // right whether or not they tie.
    if may_tie(v) && exact_digits(v) == Some(digits.len() + 1) {
        let _ = std::io::Write::write_fmt(out, format_args!("{v}"));
        return;
    }
    if negative {
        out.push(b'-');
    }
    let n = digits.len() as i32;
    if decimal_point <= 0 {
        out.extend_from_slice(b"0.");
        out.extend(std::iter::repeat_n(b'0', (-decimal_point) as usize));
        out.extend_from_slice(digits);
    } else if decimal_point >= n {
        out.extend_from_slice(digits);
        out.extend(std::iter::repeat_n(b'0', (decimal_point - n) as usize));
    } else {
        let (int, frac) = digits.split_at(decimal_point as usize);
        out.extend_from_slice(int);
        out.push(b'.');
        out.extend_from_slice(frac);
    }
}

/// Whether `v` could sit halfway between two shortest decimals: only a short binary fraction
/// can (at most 27 bits after the point, see [`exact_digits`]), and most telemetry values have
/// 52. One exact multiplication by 2^27 tells, where [`exact_digits`] would take a branch on
/// the length of the digits that the processor cannot predict.
fn may_tie(v: f64) -> bool {
    let scaled = v * 134_217_728.0;
    scaled == scaled.trunc()
}

/// The significant digits of a plain decimal such as `-0.00120` (3) or `1500` (2).
fn significant(text: &[u8]) -> usize {
    let digits = || text.iter().filter(|c| c.is_ascii_digit());
    let leading = digits().take_while(|&&c| c == b'0').count();
    let trailing = if text.contains(&b'.') {
        0
    } else {
        text.iter().rev().take_while(|&&c| c == b'0').count()
    };
    digits().count() - leading - trailing
}

/// The number of significant decimal digits of `v`'s exact binary value, when it has at most 19
/// (more cannot tie with a shortest decimal, which has at most 17).
fn exact_digits(v: f64) -> Option<usize> {
    let bits = v.abs().to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (mut m, mut e) = if exponent == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), exponent - 1075)
    };
    let zeros = m.trailing_zeros();
    m >>= zeros;
    e += zeros as i32;
    // v = m 2^e with m odd: an integer if e ≥ 0, else m 5^-e / 10^-e (ending in 5).
    // m 5^k has at least 0.69 k digits: beyond k = 27 it has more than 19.
    let exact = if e >= 0 {
        (e < 75).then(|| u128::from(m) << e)?
    } else if e < -27 {
        return None;
    } else {
        5u128.pow((-e) as u32).checked_mul(u128::from(m))?
    };
    let mut significant = exact;
    while significant % 10 == 0 {
        significant /= 10;
    }
    (significant < 10u128.pow(19)).then(|| significant.ilog10() as usize + 1)
}

fn parse_exponent(text: &[u8]) -> i32 {
    let (sign, digits) = match text.split_first() {
        Some((b'-', rest)) => (-1, rest),
        Some((b'+', rest)) => (1, rest),
        _ => (1, text),
    };
    sign * digits
        .iter()
        .fold(0i32, |acc, &d| acc * 10 + i32::from(d - b'0'))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn text(v: f64) -> String {
        let mut out = Vec::new();
        push(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn examples() {
        assert_eq!(text(0.009), "0.009");
        assert_eq!(text(250.0), "250");
        assert_eq!(text(-0.0), "0");
        assert_eq!(text(1e-7), "0.0000001");
        assert_eq!(text(1e21), "1000000000000000000000");
        assert_eq!(text(-1.5e-300), format!("{}", -1.5e-300));
        assert_eq!(text(f64::NAN), "NaN");
        assert_eq!(text(f64::NEG_INFINITY), "-inf");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 100_000, rng_seed: proptest::test_runner::RngSeed::Fixed(7), ..ProptestConfig::default() })]
        /// Byte for byte what `{}` prints, for any bit pattern but −0.
        #[test]
        fn same_text_as_display(bits in any::<u64>()) {
            let v = f64::from_bits(bits);
            prop_assume!(!(v == 0.0 && v.is_sign_negative()));
            prop_assert_eq!(text(v), format!("{v}"));
        }

        /// Where ties between two 17-digit decimals are common (2^-5 fractions of 13-digit values).
        #[test]
        fn same_text_as_display_where_ties_are_common(v in 1e11f64..1e16) {
            prop_assert_eq!(text(v), format!("{v}"));
        }

        #[test]
        fn same_text_as_display_for_telemetry_sized_numbers(v in -1e6f64..1e6) {
            prop_assert_eq!(text(v), format!("{v}"));
        }
    }
}
