//! Reproducible random numbers for jitter, test matrices and start vectors: the same seed gives
//! the same numbers on every machine. The one generator of the crate, its tests and benches.

/// SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014; Vigna's reference `splitmix64.c`): the state advances by the golden-ratio
/// increment 0x9E3779B97F4A7C15 and each output is the state through the mixer
/// `z ← (z ⊕ z≫30)·0xBF58476D1CE4E5B9`, `z ← (z ⊕ z≫27)·0x94D049BB133111EB`, `z ⊕ z≫31`.
/// The field is the state (the seed before the first draw).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The generator seeded with `seed`.
    pub fn new(seed: u64) -> SplitMix64 {
        SplitMix64(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [−1, 1): the top 53 bits as `j/2^52 − 1`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Uniform in [0, 1), a multiple of 2⁻⁵³.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * 2f64.powi(-53)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// An integer in 0..n (`next_u64() mod n`: the bias, below n/2⁶⁴, is immaterial for test
    /// data). `n` must be positive.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
}

/// A deterministic uniform number in [−1, 1) ([`SplitMix64::uniform`]), advancing `state`.
pub fn uniform(state: &mut u64) -> f64 {
    let mut g = SplitMix64(*state);
    let x = g.uniform();
    *state = g.0;
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_gives_the_reference_sequence() {
        // Vigna's splitmix64.c seeded with 1234567 (the sequence Rosetta Code's SplitMix64 task
        // publishes; recomputed here with Python's arbitrary-precision integers).
        let mut g = SplitMix64::new(1_234_567);
        let expected = [
            6_457_827_717_110_365_317,
            3_203_168_211_198_807_973,
            9_817_491_932_198_370_423,
            4_593_380_528_125_082_431,
            16_408_922_859_458_223_821,
        ];
        for e in expected {
            assert_eq!(g.next_u64(), e);
        }
    }

    #[test]
    fn the_floats_are_the_top_bits_in_their_ranges() {
        let mut a = SplitMix64::new(1_234_567);
        let mut b = a;
        // 6457827717110365317 >> 11 = 3153236189995295; / 2^52 − 1.
        let top = 6_457_827_717_110_365_317u64 >> 11;
        assert_eq!(a.uniform(), top as f64 / 4_503_599_627_370_496.0 - 1.0);
        assert_eq!(b.unit(), top as f64 / 9_007_199_254_740_992.0);
        let mut state = 1_234_567;
        let mut c = SplitMix64::new(1_234_567);
        for _ in 0..100 {
            let x = uniform(&mut state);
            assert_eq!(x, c.uniform());
            assert!((-1.0..1.0).contains(&x));
        }
        assert_eq!(state, c.0);
        let mut d = SplitMix64::new(7);
        assert!((0..1000).all(|_| d.below(10) < 10 && (2.0..3.0).contains(&d.range(2.0, 3.0))));
    }
}
