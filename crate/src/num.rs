//! Rounding to integers without a call into libm. x86-64's baseline (the portable build) has no
//! rounding instruction, so `f64::floor` and friends are function calls there; these run per
//! face in the verifier and per column in the voxelizer. The same results as `std`'s, sign of
//! zero aside. Elsewhere (wasm has `f64.floor`) they are `std`'s.

/// Above this magnitude every f64 is an integer.
const INTEGRAL: f64 = 4_503_599_627_370_496.0; // 2⁵²

/// ⌊x⌋ (integers, infinities and NaN unchanged).
#[inline]
pub fn floor(x: f64) -> f64 {
    if cfg!(target_arch = "x86_64") && !cfg!(target_feature = "sse4.1") {
        if x.is_nan() || x.abs() >= INTEGRAL {
            return x;
        }
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    } else {
        x.floor()
    }
}

/// ⌈x⌉, as [`floor`].
#[inline]
pub fn ceil(x: f64) -> f64 {
    -floor(-x)
}

/// x rounded to the nearest integer, half-way cases away from zero (`f64::round`), as
/// [`floor`].
#[inline]
pub fn round(x: f64) -> f64 {
    if cfg!(target_arch = "x86_64") && !cfg!(target_feature = "sse4.1") {
        if x.is_nan() || x.abs() >= INTEGRAL {
            return x;
        }
        let t = x as i64 as f64; // towards zero; x − t is exact
        let f = x - t;
        if f >= 0.5 {
            t + 1.0
        } else if f <= -0.5 {
            t - 1.0
        } else {
            t
        }
    } else {
        x.round()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_ceil_and_round_agree_with_std() {
        let mut xs = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            1.0 - f64::EPSILON,
            -1.0 + f64::EPSILON,
            1e-300,
            -1e-300,
            INTEGRAL - 0.5,
            -(INTEGRAL - 0.5),
            INTEGRAL,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
        ];
        let mut rng = crate::test_util::Lcg(7);
        for _ in 0..100_000 {
            let seed = rng.next_u64();
            let scale = [1.0, 100.0, 1e6, 1e15][(seed >> 60) as usize % 4];
            xs.push(((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale);
            xs.push(f64::from_bits(seed)); // any bit pattern, NaN included
        }
        for x in xs {
            for (name, got, want) in [
                ("floor", floor(x), x.floor()),
                ("ceil", ceil(x), x.ceil()),
                ("round", round(x), x.round()),
            ] {
                assert!(
                    got == want || (got.is_nan() && want.is_nan()),
                    "{name}({x:e}) = {got:e}, std gives {want:e}"
                );
            }
        }
    }
}
