//! Reproducible random numbers for jitter, test matrices and start vectors: the same seed gives
//! the same numbers on every machine.

/// A deterministic uniform number in [−1, 1) (splitmix64; Steele, Lea & Flood, "Fast
/// splittable pseudorandom number generators", OOPSLA 2014), advancing `state`.
pub fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}
