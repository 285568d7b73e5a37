//! Placements of case operands: exact ones (signed axis permutations, dyadic translations, a half
//! turn about the axis) that keep shared planes and coincident vertices exact, and random rigid
//! motions (a uniform random unit quaternion and a translation).

use glam::{DMat3, DMat4, DQuat, DVec3};

use super::rng::SplitMix64;

/// A rotation of the body about its own axis (+Y), applied before its [`Frame`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Spin {
    /// No rotation.
    None,
    /// Half a turn, done exactly: (x, y, z) → (−x, y, −z).
    HalfTurn,
    /// An arbitrary angle in radians (rounded like any rotation).
    Radians(f64),
}

/// Where a body goes after its spin.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Frame {
    /// A rotation of the cube's symmetry group (a signed permutation matrix with determinant +1)
    /// and a translation. With dyadic translations and coordinates, every coordinate that was a
    /// dyadic value stays exactly one, so coplanar faces stay coplanar.
    Exact {
        /// Row `i`: output axis `i` is `sign · input[axis]`.
        axes: [(usize, f64); 3],
        /// Added after the rotation.
        translation: DVec3,
    },
    /// A general rigid motion.
    Rigid {
        /// Unit quaternion.
        rotation: DQuat,
        /// Added after the rotation.
        translation: DVec3,
    },
}

impl Frame {
    /// The identity.
    pub const IDENTITY: Frame = Frame::Exact { axes: [(0, 1.0), (1, 1.0), (2, 1.0)], translation: DVec3::ZERO };

    /// A pure translation (exact when `t` and the coordinates are dyadic and small).
    pub fn translation(t: DVec3) -> Frame {
        Frame::Exact { axes: [(0, 1.0), (1, 1.0), (2, 1.0)], translation: t }
    }

    /// The affine matrix.
    pub fn matrix(&self) -> DMat4 {
        match *self {
            Frame::Exact { axes, translation } => {
                let mut cols = [DVec3::ZERO; 3];
                for (row, (axis, sign)) in axes.iter().enumerate() {
                    cols[*axis][row] = *sign;
                }
                let m = DMat3::from_cols(cols[0], cols[1], cols[2]);
                DMat4::from_mat3_translation(m, translation)
            }
            Frame::Rigid { rotation, translation } => DMat4::from_rotation_translation(rotation, translation),
        }
    }
}

impl Spin {
    /// The rotation matrix about +Y.
    pub fn matrix(&self) -> DMat4 {
        match *self {
            Spin::None => DMat4::IDENTITY,
            Spin::HalfTurn => DMat4::from_mat3(DMat3::from_diagonal(DVec3::new(-1.0, 1.0, -1.0))),
            Spin::Radians(a) => DMat4::from_rotation_y(a),
        }
    }
}

/// One of the 24 rotations of the cube, uniformly.
pub fn random_exact_rotation(rng: &mut SplitMix64) -> [(usize, f64); 3] {
    const PERMS: [[usize; 3]; 6] = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let perm = PERMS[rng.index(6)];
    let odd = matches!(perm, [0, 2, 1] | [1, 0, 2] | [2, 1, 0]);
    let s0 = if rng.chance(0.5) { 1.0 } else { -1.0 };
    let s1 = if rng.chance(0.5) { 1.0 } else { -1.0 };
    // The last sign makes the determinant +1: sign(perm) · s0 · s1 · s2 = 1.
    let s2 = if odd { -s0 * s1 } else { s0 * s1 };
    [(perm[0], s0), (perm[1], s1), (perm[2], s2)]
}

/// A uniformly random unit quaternion (Shoemake's method).
pub fn random_quaternion(rng: &mut SplitMix64) -> DQuat {
    let (u1, u2, u3) = (rng.unit(), rng.unit(), rng.unit());
    let tau = std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(a * (tau * u2).sin(), a * (tau * u2).cos(), b * (tau * u3).sin(), b * (tau * u3).cos()).normalize()
}

/// A random exact frame: a cube rotation and a dyadic translation in [−t, t]³ (multiples of 1/8).
pub fn random_exact_frame(rng: &mut SplitMix64, t: f64) -> Frame {
    let axes = random_exact_rotation(rng);
    let translation = DVec3::new(rng.dyadic(-t, t, 3), rng.dyadic(-t, t, 3), rng.dyadic(-t, t, 3));
    Frame::Exact { axes, translation }
}

/// A random rigid frame: uniform rotation and a translation in [−t, t]³.
pub fn random_rigid_frame(rng: &mut SplitMix64, t: f64) -> Frame {
    let rotation = random_quaternion(rng);
    let translation = DVec3::new(rng.range_f64(-t, t), rng.range_f64(-t, t), rng.range_f64(-t, t));
    Frame::Rigid { rotation, translation }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_rotations_are_proper_and_exact() {
        let mut rng = SplitMix64::new(11);
        for _ in 0..200 {
            let f = Frame::Exact { axes: random_exact_rotation(&mut rng), translation: DVec3::new(0.125, -0.5, 2.0) };
            let m = f.matrix();
            assert_eq!(DMat3::from_mat4(m).determinant(), 1.0);
            let p = DVec3::new(0.1, 0.7, -0.3);
            let q = m.transform_point3(p);
            // Each output coordinate is one input coordinate plus a dyadic shift, rounded once.
            let back: Vec<f64> = q.to_array().iter().zip([0.125, -0.5, 2.0]).map(|(c, t)| (c - t).abs()).collect();
            for c in back {
                assert!([0.1f64, 0.7, 0.3].iter().any(|&x| (x - c).abs() <= 4.0 * f64::EPSILON), "{q:?}");
            }
        }
    }

    #[test]
    fn half_turn_is_exact() {
        let p = DVec3::new(0.3, 1.5, -0.7);
        assert_eq!(Spin::HalfTurn.matrix().transform_point3(p), DVec3::new(-0.3, 1.5, 0.7));
    }

    #[test]
    fn random_quaternions_are_unit() {
        let mut rng = SplitMix64::new(5);
        for _ in 0..100 {
            assert!((random_quaternion(&mut rng).length() - 1.0).abs() < 1e-15);
        }
    }
}
