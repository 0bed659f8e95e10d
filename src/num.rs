//! Numbers in messages: every float a message prints goes through [`Num`], so that a value
//! that is 0.01 up to rounding reads `0.01`, not `9.999999999999998e-3`.

use std::fmt;

/// Significant digits a message keeps: enough to tell any two values a user sets apart, few
/// enough to drop the rounding of a sum or a difference of times.
const DIGITS: usize = 12;

/// A float shown for a message: rounded to 12 significant digits, then written in the shortest
/// form that reads back as that rounded value; plain below 1e15 and from 1e-5 on, with an
/// exponent outside. NaN and infinities as Rust writes them (`NaN`, `inf`, `-inf`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl Num {
    /// The value rounded to 12 significant digits.
    pub fn rounded(self) -> f64 {
        let x = self.0;
        if !x.is_finite() || x == 0.0 {
            // Also turns -0 into 0.
            return x + 0.0;
        }
        // Rounding in decimal, through the formatter: exact, unlike a scaling by 10^k.
        format!("{:.*e}", DIGITS - 1, x).parse().unwrap_or(x)
    }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.rounded();
        let a = x.abs();
        if a != 0.0 && a.is_finite() && !(1e-5..1e15).contains(&a) {
            write!(f, "{x:e}")
        } else {
            write!(f, "{x}")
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
