//! How numbers read in messages: the scenario's errors and the laws' conditions print gains and
//! bounds the same way.

/// `v` with at most six decimals, for messages (0.30000000000000004 reads as 0.3).
pub fn round6(v: f64) -> f64 {
    (v * 1e6).round() / 1e6
}

/// `v` for a message: in exponent form when very large or small, where `{}` would print hundreds
/// of digits (1e300) or zeros.
pub fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-6..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
