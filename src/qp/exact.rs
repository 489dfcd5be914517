//! Exact sums of products of floating-point numbers: a fixed-point accumulator wide
//! enough for every product of two finite f64s, so that a certificate's arithmetic is
//! checked without rounding (a sum that is zero is zero, a sign is the true sign).
//!
//! Every finite f64 is m·2^e with an integer m < 2^53; a product of two is an integer
//! below 2^106 times 2^(e₁ + e₂), e₁ + e₂ ≥ −2148. The accumulator holds the sum as
//! 32-bit limbs from 2^−2176 up, each in an i64 so that carries can wait.

use std::cmp::Ordering;

/// Exponent of the lowest limb's lowest bit: below every product's (−2148), a multiple
/// of the limb width.
const LOWEST: i32 = -2176;
/// Bits per limb.
const LIMB: i32 = 32;
/// Limbs: from 2^−2176 to past 2^2048 (the largest product, 2^1024·2^1024), with room
/// for carries.
const LIMBS: usize = 140;
/// Additions between carry passes: each adds less than 2^33 to a limb, so an i64 limb
/// stays far from overflow.
const CARRY_EVERY: u32 = 1 << 20;

/// An exact sum of products of finite f64s.
#[derive(Clone)]
pub(crate) struct ExactSum {
    limbs: Vec<i64>,
    pending: u32,
    /// A non-finite term was added: the sum is not a number.
    invalid: bool,
}

impl std::fmt::Debug for ExactSum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut s = self.clone();
        f.debug_struct("ExactSum")
            .field("bounds", &s.bounds())
            .finish()
    }
}

/// m and e with x = m·2^e exactly (m signed, |m| < 2^53); `None` for 0 or non-finite.
fn split(x: f64) -> Option<(i64, i32)> {
    if x == 0.0 || !x.is_finite() {
        return None;
    }
    let bits = x.to_bits();
    let exponent = ((bits >> 52) & 0x7ff) as i32;
    let fraction = (bits & ((1 << 52) - 1)) as i64;
    let (m, e) = if exponent == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1 << 52), exponent - 1075)
    };
    Some((if x < 0.0 { -m } else { m }, e))
}

impl ExactSum {
    /// Zero.
    pub(crate) fn new() -> Self {
        ExactSum {
            limbs: vec![0; LIMBS],
            pending: 0,
            invalid: false,
        }
    }

    /// Adds a·b exactly.
    pub(crate) fn add_product(&mut self, a: f64, b: f64) {
        if !a.is_finite() || !b.is_finite() {
            self.invalid = true;
            return;
        }
        let (Some((ma, ea)), Some((mb, eb))) = (split(a), split(b)) else {
            return;
        };
        let negative = (ma < 0) != (mb < 0);
        let m = (ma.unsigned_abs() as u128) * (mb.unsigned_abs() as u128);
        self.add_scaled(m, ea + eb, negative);
    }

    /// Adds a exactly.
    #[cfg(test)]
    pub(crate) fn add(&mut self, a: f64) {
        self.add_product(a, 1.0);
    }

    /// Adds ±m·2^e, m < 2^106.
    fn add_scaled(&mut self, m: u128, e: i32, negative: bool) {
        let offset = (e - LOWEST) as usize;
        let (k, s) = (offset / LIMB as usize, (offset % LIMB as usize) as u32);
        let sign = if negative { -1 } else { 1 };
        // m = hi·2^64 + lo; each part shifted by s < 32 fits in 96 bits: three limbs.
        for (part, at) in [(m as u64, k), ((m >> 64) as u64, k + 2)] {
            let v = (part as u128) << s;
            for c in 0..3 {
                let chunk = ((v >> (32 * c)) & 0xffff_ffff) as i64;
                if chunk != 0 {
                    self.limbs[at + c] += sign * chunk;
                }
            }
        }
        self.pending += 1;
        if self.pending >= CARRY_EVERY {
            self.carry();
        }
    }

    /// Propagates carries: every limb but the top one in [0, 2^32), the top one signed.
    fn carry(&mut self) {
        for k in 0..LIMBS - 1 {
            let c = self.limbs[k] >> LIMB;
            self.limbs[k] -= c << LIMB;
            self.limbs[k + 1] += c;
        }
        self.pending = 0;
    }

    /// The sign of the sum; `None` if a non-finite term was added.
    pub(crate) fn sign(&mut self) -> Option<Ordering> {
        if self.invalid {
            return None;
        }
        self.carry();
        let top = self.limbs[LIMBS - 1];
        Some(if top != 0 {
            top.cmp(&0)
        } else if self.limbs.iter().any(|&l| l != 0) {
            Ordering::Greater
        } else {
            Ordering::Equal
        })
    }

    /// Bounds (lower, upper) on the sum in f64, each within two units in the last place
    /// of it; (NaN, NaN) if a non-finite term was added.
    pub(crate) fn bounds(&mut self) -> (f64, f64) {
        let Some(sign) = self.sign() else {
            return (f64::NAN, f64::NAN);
        };
        if sign == Ordering::Equal {
            return (0.0, 0.0);
        }
        // The magnitude's limbs, all in [0, 2^32) after a carry.
        let mut mag = self.limbs.clone();
        if sign == Ordering::Less {
            for l in &mut mag {
                *l = -*l;
            }
            for k in 0..LIMBS - 1 {
                let c = mag[k] >> LIMB;
                mag[k] -= c << LIMB;
                mag[k + 1] += c;
            }
        }
        let h = (0..LIMBS).rev().find(|&k| mag[k] != 0).unwrap_or(0);
        let lo = h.saturating_sub(2);
        let mut top: u128 = 0;
        for k in (lo..=h).rev() {
            top = (top << LIMB) | mag[k] as u128;
        }
        // |sum| ∈ [top, top + 1)·2^(32·lo + LOWEST); f64(top) is within half an ulp.
        let approx = scale2(top as f64, LIMB * lo as i32 + LOWEST);
        let (low, high) = (approx.next_down().max(0.0), approx.next_up());
        if sign == Ordering::Less {
            (-high, -low)
        } else {
            (low, high)
        }
    }
}

/// x·2^e, saturating to ±∞ or 0 (the bounds above stay bounds).
fn scale2(mut x: f64, mut e: i32) -> f64 {
    while e > 600 {
        x *= 2f64.powi(600);
        e -= 600;
    }
    while e < -600 {
        x *= 2f64.powi(-600);
        e += 600;
    }
    x * 2f64.powi(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_that_cancel_exactly_are_zero() {
        // 0.1·3 − 0.3 is 5.55e-17 in f64 arithmetic; here it is the exact difference of
        // the two f64s 0.1·3 (as a product) and 0.3, which is not zero either: both are
        // exact values of their binary inputs. But a·b − b·a, and x + y − x − y, are.
        let mut s = ExactSum::new();
        s.add_product(0.1, 3.0);
        s.add_product(-3.0, 0.1);
        assert_eq!(s.sign(), Some(Ordering::Equal));
        let mut s = ExactSum::new();
        for v in [1e300, 1.0, -1e300, 1e-300, -1.0, -1e-300] {
            s.add(v);
        }
        assert_eq!(s.sign(), Some(Ordering::Equal));
        assert_eq!(s.bounds(), (0.0, 0.0));
    }

    #[test]
    fn a_tiny_remainder_keeps_its_sign() {
        // 1e300 + 2^-1074 − 1e300: f64 arithmetic gives 0; the exact sum is the
        // smallest subnormal.
        let tiny = f64::from_bits(1);
        let mut s = ExactSum::new();
        s.add(1e300);
        s.add(tiny);
        s.add(-1e300);
        assert_eq!(s.sign(), Some(Ordering::Greater));
        let (lo, hi) = s.bounds();
        assert!(lo <= tiny && tiny <= hi, "{lo:e} {hi:e}");
        // products down to 2^-2148 (two subnormals) are held too
        let mut s = ExactSum::new();
        s.add_product(tiny, tiny);
        s.add_product(-tiny, tiny);
        s.add_product(tiny, -tiny);
        assert_eq!(s.sign(), Some(Ordering::Less));
    }

    #[test]
    fn bounds_enclose_the_exact_value_of_a_rounded_sum() {
        // Σ 0.1 over 10 terms, exactly: 10 times the f64 0.1 (= 0.1000000000000000055…),
        // i.e. 1.000000000000000055…, which f64 sums miss. The bounds are two adjacent
        // f64s around it: 1 and 1 + 2^-52.
        let mut s = ExactSum::new();
        for _ in 0..10 {
            s.add(0.1);
        }
        let (lo, hi) = s.bounds();
        assert!(lo <= 1.0 && hi >= 1.0 + f64::EPSILON, "{lo} {hi}");
        assert!(hi - lo <= 4.0 * f64::EPSILON, "{lo} {hi}");
        // negative sums mirror
        let mut s = ExactSum::new();
        for _ in 0..10 {
            s.add(-0.1);
        }
        let (lo2, hi2) = s.bounds();
        assert_eq!((lo2, hi2), (-hi, -lo));
        // products at the top of the range: 1e300·1e8 overflows f64, not the sum
        let mut s = ExactSum::new();
        s.add_product(1e300, 1e8);
        s.add_product(-1e300, 1e8);
        s.add(-2.0);
        assert_eq!(s.sign(), Some(Ordering::Less));
        assert_eq!(s.bounds().0, -2.0f64.next_up());
    }

    #[test]
    fn many_terms_carry_without_overflow() {
        // 3·2^20 + 5 additions of (2^32 − 1)·2^-2048-ish chunks and their negations
        let mut s = ExactSum::new();
        let x = 0.999_999_999_999_999_9;
        for _ in 0..(3 << 20) {
            s.add_product(x, x);
        }
        for _ in 0..(3 << 20) {
            s.add_product(-x, x);
        }
        assert_eq!(s.sign(), Some(Ordering::Equal));
    }

    #[test]
    fn a_non_finite_term_makes_the_sum_unknown() {
        let mut s = ExactSum::new();
        s.add(1.0);
        s.add_product(f64::INFINITY, 0.0);
        assert_eq!(s.sign(), None);
        assert!(s.bounds().0.is_nan());
    }
}
