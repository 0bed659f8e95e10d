//! Numbers in messages: every float a message prints goes through [`Num`], so that a value
//! that is 0.01 up to rounding reads `0.01`, not `9.999999999999998e-3`.

use std::fmt;

/// Significant digits a message keeps: enough to tell any two values a user sets apart, few
/// enough to drop the rounding of a sum or a difference of times.
const DIGITS: usize = 12;

/// A float shown for a message: rounded to 12 significant digits, trailing zeros dropped; plain
/// below 1e15 and from 1e-5 on, with an exponent outside. NaN and infinities as Rust writes them (`NaN`, `inf`, `-inf`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if !x.is_finite() {
            return write!(f, "{x}");
        }
        if x == 0.0 {
            // Also -0.
            return f.write_str("0");
        }
        // Rounded in decimal by the formatter (exact, unlike a scaling by 10^k), then written
        // from its digits: no float parsing, which would bring its tables into the library.
        let sci = format!("{:.*e}", DIGITS - 1, x);
        let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
        let exp: i32 = exp.parse().unwrap_or(0);
        let (sign, mantissa) = match mantissa.strip_prefix('-') {
            Some(m) => ("-", m),
            None => ("", mantissa),
        };
        let all: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
        let digits = all.trim_end_matches('0');
        let (lead, rest) = digits.split_at(1);
        if !(-5..15).contains(&exp) {
            let point = if rest.is_empty() { "" } else { "." };
            return write!(f, "{sign}{lead}{point}{rest}e{exp}");
        }
        if exp < 0 {
            let zeros = "0".repeat((-exp - 1) as usize);
            return write!(f, "{sign}0.{zeros}{digits}");
        }
        let int_len = exp as usize + 1;
        if digits.len() <= int_len {
            let zeros = "0".repeat(int_len - digits.len());
            write!(f, "{sign}{digits}{zeros}")
        } else {
            let (int, frac) = digits.split_at(int_len);
            write!(f, "{sign}{int}.{frac}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn rounding_noise_disappears_and_set_values_stay() {
        let cases: [(f64, &str); 14] = [
            (0.01 - 1e-18, "0.01"),
            (9.999999999999998e-3, "0.01"),
            (0.1 + 0.2, "0.3"),
            (3.0 * 1.1, "3.3"),
            (-0.0, "0"),
            (0.0, "0"),
            (22.18273246455367, "22.1827324646"),
            (1.0 / 3.0, "0.333333333333"),
            (-2.5e-7, "-2.5e-7"),
            (1e20, "1e20"),
            (123456.0, "123456"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, want) in cases {
            assert_eq!(Num(x).to_string(), want, "{x:e}");
        }
        // 12 digits tell apart values that differ in the 12th.
        assert_ne!(
            Num(1.00000000001).to_string(),
            Num(1.00000000002).to_string()
        );
    }
}
