//! Branch-free single-precision `log2`, `exp2` and `pow` for the batch evaluator's
//! vectorised loops (the standard library's versions are calls into libm, which stop
//! the compiler from vectorising a loop).
//!
//! Accuracy on the domain the lighting equation uses (`x` in `[0, 1 + 1e-6]`,
//! exponent in `[0, 128]`): relative error of [`pow`] below `2.5e-7 + 2e-7 |y|` with
//! `y = exponent * log2(x)` (the rounding of `y` to f32 is the second term; it only
//! matters where the result `2^y` is small), measured by the tests below against
//! `f64::powf`.
//!
//! Each function takes `FMA`: `true` evaluates its polynomials with fused multiply-adds
//! (one rounding, half the latency), for code compiled where the processor has them
//! (the batch evaluator's AVX2 and AVX-512 versions); `false` uses plain multiplies
//! and adds, which is what a target without FMA must do (`mul_add` would call libm).

/// `a * b + c`, fused when `FMA`.
#[inline(always)]
#[must_use]
pub fn madd<const FMA: bool>(a: f32, b: f32, c: f32) -> f32 {
    if FMA { a.mul_add(b, c) } else { a * b + c }
}

/// `log2(x)` for finite `x >= 0`; returns `-1e30` for `x = 0` so that
/// `exponent * log2(0)` is `0` for exponent 0 (`0^0 = 1`) and hugely negative otherwise.
#[inline(always)]
#[must_use]
pub fn log2<const FMA: bool>(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    // Mantissa in [1, 2), then moved to [sqrt(1/2), sqrt(2)) so that u below is small.
    let mantissa = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    let big = mantissa > std::f32::consts::SQRT_2;
    let mantissa = if big { mantissa * 0.5 } else { mantissa };
    let exponent = if big { exponent + 1 } else { exponent } as f32;
    // log2(1 + u) = u p(u) for u = m - 1 in [-0.293, 0.414] (exact: Sterbenz), p a
    // degree-8 least-squares fit at Chebyshev nodes: 2.7e-8 relative in exact
    // arithmetic, 1.4e-7 evaluated in f32. No division (its throughput dominated).
    let u = mantissa - 1.0;
    let p = madd::<FMA>(u, 0.126_148_4, -0.207_420_99);
    let p = madd::<FMA>(u, p, 0.215_669_87);
    let p = madd::<FMA>(u, p, -0.238_920_35);
    let p = madd::<FMA>(u, p, 0.287_918_33);
    let p = madd::<FMA>(u, p, -0.360_704_84);
    let p = madd::<FMA>(u, p, 0.480_910_6);
    let p = madd::<FMA>(u, p, -0.721_347_33);
    let p = madd::<FMA>(u, p, std::f32::consts::LOG2_E);
    let result = madd::<FMA>(u, p, exponent);
    if x > 0.0 { result } else { -1e30 }
}

/// `2^y`; results below `2^-126` flush to 0 and results above `2^128` are `+inf`.
#[inline(always)]
#[must_use]
pub fn exp2<const FMA: bool>(y: f32) -> f32 {
    let y = y.clamp(-127.0, 129.0);
    let whole = (y + 0.5).floor();
    let fraction = y - whole; // in [-0.5, 0.5]
    let z = fraction * std::f32::consts::LN_2;
    // exp(z) for |z| <= 0.347, Taylor to z^7 (remainder below 6e-9).
    let poly = madd::<FMA>(z, 1.0 / 5040.0, 1.0 / 720.0);
    let poly = madd::<FMA>(z, poly, 1.0 / 120.0);
    let poly = madd::<FMA>(z, poly, 1.0 / 24.0);
    let poly = madd::<FMA>(z, poly, 1.0 / 6.0);
    let poly = madd::<FMA>(z, poly, 0.5);
    let poly = madd::<FMA>(z, poly, 1.0);
    let poly = madd::<FMA>(z, poly, 1.0);
    // 2^whole built from its exponent bits without a float-to-int conversion (which
    // compilers do not vectorise, because Rust's `as` saturates): adding 2^23 to the
    // biased exponent (an integer in [0, 255]) leaves it in the low mantissa bits.
    let biased = (whole + 127.0).clamp(0.0, 255.0) + 8_388_608.0;
    let scale = f32::from_bits((biased.to_bits() - 0x4b00_0000) << 23);
    if whole < -126.0 { 0.0 } else { poly * scale }
}

/// `x^e` for `x >= 0` and `e >= 0`, with `x^0 = 1` for every `x` (so `0^0 = 1`).
#[inline(always)]
#[must_use]
pub fn pow<const FMA: bool>(x: f32, e: f32) -> f32 {
    exp2::<FMA>(e * log2::<FMA>(x))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log2_is_accurate_over_the_unit_interval_and_beyond() {
        log2_accuracy::<false>();
        log2_accuracy::<true>();
    }

    fn log2_accuracy<const FMA: bool>() {
        let log2 = log2::<FMA>;
        let mut worst: f64 = 0.0;
        for i in 1..=200_000 {
            let x = i as f32 / 100_000.0; // (0, 2]
            let exact = f64::from(x).log2();
            let err = (f64::from(log2(x)) - exact).abs() / exact.abs().max(1e-3);
            worst = worst.max(err);
        }
        assert!(worst < 3e-7, "worst relative log2 error {worst:e}");
        assert_eq!(log2(0.0), -1e30);
    }

    #[test]
    fn exp2_is_accurate_on_non_positive_arguments() {
        exp2_accuracy::<false>();
        exp2_accuracy::<true>();
    }

    fn exp2_accuracy<const FMA: bool>() {
        let exp2 = exp2::<FMA>;
        let mut worst: f64 = 0.0;
        for i in 0..=300_000 {
            let y = -(i as f32) / 2_000.0; // [-150, 0]
            let exact = f64::from(y).exp2();
            let got = f64::from(exp2(y));
            let err = if exact < 1.2e-38 {
                got
            } else {
                (got - exact).abs() / exact
            };
            worst = worst.max(err);
        }
        assert!(worst < 2e-7, "worst relative exp2 error {worst:e}");
    }

    #[test]
    fn pow_matches_f64_powf_with_its_stated_bound() {
        pow_accuracy::<false>();
        pow_accuracy::<true>();
    }

    fn pow_accuracy<const FMA: bool>() {
        let pow = pow::<FMA>;
        for &e in &[0.0f32, 0.001, 0.5, 1.0, 2.0, 10.0, 32.0, 100.0, 128.0] {
            for i in 0..=10_000 {
                let x = i as f32 / 10_000.0;
                let exact = f64::from(x).powf(f64::from(e));
                let got = f64::from(pow(x, e));
                let y = f64::from(e) * f64::from(x).log2();
                let bound = (2.5e-7 + 2e-7 * y.abs()) * exact;
                assert!(
                    (got - exact).abs() <= bound.max(2e-38),
                    "pow({x}, {e}) = {got}, exact {exact}, bound {bound:e}"
                );
            }
        }
    }

    #[test]
    fn pow_has_the_limits_of_the_model() {
        let pow = pow::<true>;
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(0.0, 1.0), 0.0);
        assert_eq!(pow(0.0, 1e-3), 0.0);
        assert_eq!(pow(1.0, 128.0), 1.0);
        assert_eq!(pow(0.37, 0.0), 1.0);
    }
}
