//! Text numbers that round-trip: shortest f64 formatting, and token parsing with a place.

use std::fmt;

/// Formats an f64 with the fewest digits that parse back to the same bits (Rust's shortest
/// round-trip algorithm), in positional notation for ordinary magnitudes and in exponent notation
/// for very small or large ones, where positional would spell out hundreds of zeros.
pub(crate) struct Shortest(pub f64);

impl fmt::Display for Shortest {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Shortest round-trip formatting of an f32 (for colours).
pub(crate) struct Shortest32(pub f32);

impl fmt::Display for Shortest32 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_formatting_round_trips_bitwise() {
        for x in [0.1, -0.0, 1.0 / 3.0, 1e-300, 5e-324, 1.7976931348623157e308, 123456.789, -2.5e-7, 1e16] {
            let s = Shortest(x).to_string();
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {s}");
        }
        assert_eq!(Shortest(0.1).to_string(), "0.1");
        assert_eq!(Shortest(1e-300).to_string(), "1e-300");
    }

    #[test]
    fn shortest_f32_formatting_round_trips_bitwise() {
        for x in [0.8f32, 0.21404114, 1.0, 0.0, 1e-30] {
            let back: f32 = Shortest32(x).to_string().parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits());
        }
    }
}
