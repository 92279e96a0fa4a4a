//! Four `f64` lanes for the planar track's block kernel (`rrr.rs`): plain
//! arrays whose operations act lane by lane, written so that the compiler
//! turns each into one vector instruction (two on the baseline x86-64's
//! 2-wide SSE2, one with AVX2). Every operation is the IEEE operation of
//! each lane (`+`, `-`, `*`, `/`, `sqrt` correctly rounded, nothing fused or
//! reassociated), so a lane computes bit for bit what the same expression
//! computes on one `f64`.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// How many samples a block holds.
pub(super) const LANES: usize = 4;

/// One `f64` per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct F4(pub(super) [f64; LANES]);

impl F4 {
    /// The same value in every lane.
    #[inline(always)]
    pub(super) fn splat(v: f64) -> Self {
        Self([v; LANES])
    }

    /// Lane `i` is `f(i)`.
    #[inline(always)]
    pub(super) fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|i| f(self.0[i], other.0[i])))
    }

    /// Each lane's square root.
    #[inline(always)]
    pub(super) fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// Each lane's absolute value.
    #[inline(always)]
    pub(super) fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// Whether every lane is `>= other`'s (false where either is NaN).
    /// Every lane is compared (no early exit), so the comparison stays one
    /// vector instruction.
    #[inline(always)]
    pub(super) fn all_ge(self, other: Self) -> bool {
        (0..LANES).fold(true, |all, i| all & (self.0[i] >= other.0[i]))
    }

    /// Whether some lane is `> other`'s (false where either is NaN).
    #[inline(always)]
    pub(super) fn any_gt(self, other: Self) -> bool {
        (0..LANES).fold(false, |any, i| any | (self.0[i] > other.0[i]))
    }

    /// Whether some lane is `<= other`'s (false where either is NaN).
    #[inline(always)]
    pub(super) fn any_le(self, other: Self) -> bool {
        (0..LANES).fold(false, |any, i| any | (self.0[i] <= other.0[i]))
    }
}

/// What the track's stages compute with: one `f64` (a sample) or [`F4`]
/// (a block of samples, lane by lane).
pub(super) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// The square root (of every lane).
    fn sqrt(self) -> Self;
    /// The absolute value (of every lane).
    fn abs(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

impl Real for F4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        F4::splat(v)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F4::abs(self)
    }
}

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F4 {
            type Output = F4;
            #[inline(always)]
            fn $method(self, rhs: F4) -> F4 {
                self.zip(rhs, |a, b| a $op b)
            }
        }
    };
}

lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        self.map(|a| -a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values whose operations round (and a NaN, an infinity, a signed
    /// zero, a subnormal): each lane must equal the scalar operation's
    /// bits.
    const VALUES: [f64; 8] = [
        0.1,
        -3.7e-5,
        1.0 / 3.0,
        f64::NAN,
        f64::INFINITY,
        -0.0,
        5e-324,
        4_503_599_627_370_497.0, // 2^52 + 1
    ];

    fn lanes(offset: usize) -> F4 {
        F4::from_fn(|i| VALUES[(i + offset) % VALUES.len()])
    }

    #[test]
    fn each_lane_is_the_scalar_operation_bit_for_bit() {
        for a in 0..VALUES.len() {
            for b in 0..VALUES.len() {
                let (x, y) = (lanes(a), lanes(b));
                type Op = fn(f64, f64) -> f64;
                let ops: [(F4, Op); 4] = [
                    (x + y, |a, b| a + b),
                    (x - y, |a, b| a - b),
                    (x * y, |a, b| a * b),
                    (x / y, |a, b| a / b),
                ];
                for (got, op) in ops {
                    for i in 0..LANES {
                        assert_eq!(got.0[i].to_bits(), op(x.0[i], y.0[i]).to_bits());
                    }
                }
                for i in 0..LANES {
                    assert_eq!(x.sqrt().0[i].to_bits(), x.0[i].sqrt().to_bits());
                    assert_eq!(x.abs().0[i].to_bits(), x.0[i].abs().to_bits());
                    assert_eq!((-x).0[i].to_bits(), (-x.0[i]).to_bits());
                }
            }
        }
    }

    #[test]
    fn comparisons_look_at_every_lane_and_fail_on_nan() {
        let one = F4::splat(1.0);
        let mut x = F4::splat(2.0);
        assert!(x.all_ge(one) && x.any_gt(one) && !x.any_le(one));
        x.0[3] = 1.0;
        assert!(x.all_ge(one) && !x.any_le(F4::splat(0.5)) && x.any_le(one));
        x.0[2] = f64::NAN;
        assert!(!x.all_ge(one));
        assert!(!F4::splat(f64::NAN).any_gt(one) && !F4::splat(f64::NAN).any_le(one));
        assert!(!F4::splat(f64::INFINITY).any_gt(F4::splat(f64::INFINITY)));
    }
}
