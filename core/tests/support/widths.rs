//! Every lane width this CPU has, for the tests that compare them.

use pulp::{Simd, WithSimd};

/// What `make()` computes at one lane and at each width this CPU has, with the width: 4 with
/// AVX2, 8 with AVX-512. Where the CPU has the instructions, the lanes must be there.
pub fn at_every_width<O: WithSimd>(make: impl Fn() -> O) -> Vec<(usize, O::Output)> {
    let mut out = vec![(1, Simd::vectorize(pulp::Scalar::new(), make()))];
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
            let v3 = pulp::x86::V3::try_new().expect("AVX2 detected, but no 4-lane arithmetic");
            out.push((4, Simd::vectorize(v3, make())));
        }
        if is_x86_feature_detected!("avx512f") {
            let v4 = pulp::x86::V4::try_new().expect("AVX-512 detected, but no 8-lane arithmetic");
            out.push((8, Simd::vectorize(v4, make())));
        }
    }
    out
}
