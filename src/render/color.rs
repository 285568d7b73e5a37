//! Colour spaces: linear light ↔ sRGB-encoded 8-bit values.
//!
//! Shading happens in linear light; only the final pixel is encoded. Encoding goes through a
//! 16384-entry table because `powf` per channel would cost more than the rest of the shading.

use std::sync::OnceLock;

use glam::{Vec3A, Vec4};

/// Linear RGBA colour, components nominally in [0, 1].
pub type Rgba = [f32; 4];

/// Entries of the encoding table; linear values are quantized to this many steps.
const LUT_SIZE: usize = 16384;

/// sRGB transfer function, linear [0, 1] → encoded [0, 1].
pub fn linear_to_srgb(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// Inverse sRGB transfer function, encoded [0, 1] → linear [0, 1].
pub fn srgb_to_linear(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.040_45 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Entries of the stored table: the next power of two above `LUT_SIZE`, so that masking an
/// index proves it in bounds (the entries past `LUT_SIZE` are never read; they hold 255).
const LUT_SLOTS: usize = 2 * LUT_SIZE;

fn lut() -> &'static [u8; LUT_SLOTS] {
    static LUT: OnceLock<[u8; LUT_SLOTS]> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut t = [255u8; LUT_SLOTS];
        for (i, v) in t.iter_mut().enumerate().take(LUT_SIZE + 1) {
            *v = (linear_to_srgb(i as f32 / LUT_SIZE as f32) * 255.0 + 0.5) as u8;
        }
        t
    })
}

/// A linear value (clamped to [0, 1]) as an sRGB-encoded byte, via the table.
#[inline]
pub fn encode_srgb8(x: f32) -> u8 {
    SrgbEncoder::new().encode(x)
}

/// The encoding table, fetched once for a loop of many pixels.
#[derive(Clone, Copy, Debug)]
pub struct SrgbEncoder(&'static [u8; LUT_SLOTS]);

impl SrgbEncoder {
    /// The shared table (built on first use).
    pub fn new() -> SrgbEncoder {
        SrgbEncoder(lut())
    }

    /// A linear value (clamped to [0, 1]) as an sRGB-encoded byte.
    #[inline]
    pub fn encode(&self, x: f32) -> u8 {
        // Clamped with compares that send NaN to 0 and compile to one `maxss` and one `minss`
        // (`f32::max`/`min` add NaN fix-ups). Adding 2^23 to the scaled value, in [0, 2^14],
        // leaves round(x · LUT_SIZE) in the low mantissa bits: the index without a
        // float-to-integer conversion, whose saturating semantics cost compares and branches
        // three times per pixel; the mask proves it in bounds.
        let x = if x > 0.0 { x } else { 0.0 };
        let x = if x < 1.0 { x } else { 1.0 };
        let v = x * LUT_SIZE as f32 + 8_388_608.0;
        self.0[v.to_bits() as usize & (LUT_SLOTS - 1)]
    }
}

impl SrgbEncoder {
    /// [`SrgbEncoder::encode`] of the three channels of `c`, with the clamps and the index
    /// arithmetic done once for all three in SIMD lanes (bit for bit the scalar results: the
    /// same two roundings per channel, and `max` with 0 as its second operand also sends NaN to 0).
    #[inline]
    pub fn encode3(&self, c: Vec3A) -> [u8; 3] {
        let x = c.max(Vec3A::ZERO).min(Vec3A::ONE);
        let [a, b, c] = (x * LUT_SIZE as f32 + Vec3A::splat(8_388_608.0)).to_array();
        let at = |v: f32| self.0[v.to_bits() as usize & (LUT_SLOTS - 1)];
        [at(a), at(b), at(c)]
    }
}

impl SrgbEncoder {
    /// [`SrgbEncoder::encode`] of four values (one channel of four pixels), like
    /// [`SrgbEncoder::encode3`].
    #[inline]
    pub fn encode4(&self, c: Vec4) -> [u8; 4] {
        let x = c.max(Vec4::ZERO).min(Vec4::ONE);
        let [a, b, c, d] = (x * LUT_SIZE as f32 + Vec4::splat(8_388_608.0)).to_array();
        let at = |v: f32| self.0[v.to_bits() as usize & (LUT_SLOTS - 1)];
        [at(a), at(b), at(c), at(d)]
    }
}

impl Default for SrgbEncoder {
    fn default() -> Self {
        SrgbEncoder::new()
    }
}

/// An sRGB-encoded byte as a linear value.
pub fn decode_srgb8(v: u8) -> f32 {
    srgb_to_linear(v as f32 / 255.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        for v in 0..=255u8 {
            assert_eq!(encode_srgb8(decode_srgb8(v)), v, "byte {v}");
        }
    }

    #[test]
    fn srgb_three_channels_encode_as_one_each() {
        let enc = SrgbEncoder::new();
        let mut values = vec![-1.0, -0.0, 0.0, 1e-9, 0.003_130_8, 0.5, 0.999_99, 1.0, 7.0, f32::NAN, f32::INFINITY];
        values.extend((0..=4096).map(|i| i as f32 / 4096.0 + 1e-5));
        for w in values.windows(3) {
            let c = Vec3A::new(w[0], w[1], w[2]);
            assert_eq!(enc.encode3(c), [enc.encode(w[0]), enc.encode(w[1]), enc.encode(w[2])], "{c:?}");
            let c = Vec4::new(w[0], w[1], w[2], w[0]);
            assert_eq!(enc.encode4(c), [enc.encode(w[0]), enc.encode(w[1]), enc.encode(w[2]), enc.encode(w[0])]);
        }
    }

    #[test]
    fn srgb_encoding_clamps_out_of_range_values() {
        assert_eq!(encode_srgb8(-1.0), 0);
        assert_eq!(encode_srgb8(7.0), 255);
        assert_eq!(encode_srgb8(f32::NAN), 0);
        assert!((linear_to_srgb(0.5) - 0.7354).abs() < 1e-3);
    }
}
