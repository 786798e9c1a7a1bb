//! Conversions between quaternions and BVH Euler angles (degrees, any rotation-channel order).

use glam::{DMat3, DQuat, DVec3, Quat};

use crate::channel::Channel;

/// Below this cosine of the middle angle (about 0.006° from ±90°) the decomposition treats the
/// rotation as gimbal-locked.
const GIMBAL_COS: f64 = 1e-4;

/// The rotation `R = R_order[0](angles[0]) * R_order[1](angles[1]) * R_order[2](angles[2])`,
/// angles in degrees, as BVH composes rotation channels in file order.
///
/// Each channel's axis is used, so a position channel in `order` acts like the rotation about
/// the same axis.
pub fn quat_from_euler_degrees(angles: [f32; 3], order: [Channel; 3]) -> Quat {
    let mut rotation = Quat::IDENTITY;
    for (angle, channel) in angles.into_iter().zip(order) {
        rotation *= Quat::from_axis_angle(channel.axis(), angle.to_radians());
    }
    rotation.normalize()
}

/// Euler angles in degrees, in the rotation-channel `order`, such that
/// [`quat_from_euler_degrees`] of them reproduces `q` (up to sign).
///
/// The middle angle is in `[-90, 90]`; the outer two are in `(-180, 180]`. The first angle is
/// taken from the matrix and the other two are solved against it, so the composition stays
/// accurate near gimbal lock (middle angle close to ±90°), where the last angle is kept ≈ 0.
/// Computed in `f64`.
///
/// `order` must name three different axes (like `[Zrotation, Xrotation, Yrotation]`);
/// otherwise the result is `[0.0, 0.0, 0.0]`.
pub fn euler_degrees_from_quat(q: Quat, order: [Channel; 3]) -> [f32; 3] {
    let [i, j, k] = order.map(Channel::axis_index);
    if i == j || j == k || i == k {
        return [0.0; 3];
    }
    let q = DQuat::from_xyzw(q.x.into(), q.y.into(), q.z.into(), q.w.into()).normalize();
    // Parity of the axis permutation: +1 for XYZ, YZX, ZXY; -1 for the others.
    let sign = if j == (i + 1) % 3 { 1.0 } else { -1.0 };
    let m = Matrix::of(q);
    let middle_cos = m.at(i, i).hypot(m.at(i, j));
    let first = if middle_cos < GIMBAL_COS {
        // Gimbal lock: only first ± last is defined; pick the first angle that leaves last ≈ 0.
        (sign * m.at(k, j)).atan2(m.at(j, j))
    } else {
        (-sign * m.at(j, k)).atan2(m.at(k, k))
    };
    let rest = Matrix::of(DQuat::from_axis_angle(unit_axis(i), first).conjugate() * q);
    let middle = (sign * rest.at(i, k)).atan2(rest.at(k, k));
    let last = (sign * rest.at(j, i)).atan2(rest.at(j, j));
    [first, middle, last].map(|angle| angle.to_degrees() as f32)
}

/// Of all Euler triples equivalent to `angles` (adding multiples of 360° to any angle, or the
/// mirror solution `(a + 180, 180 - b, c + 180)`), the one closest to `previous`.
///
/// Use it between consecutive frames so exported channel curves do not jump by 360°.
/// Valid for any order of three different axes.
pub fn closest_equivalent_euler_degrees(angles: [f32; 3], previous: [f32; 3]) -> [f32; 3] {
    let [a, b, c] = angles;
    let mirrored = [a + 180.0, 180.0 - b, c + 180.0];
    let direct = unwrap_towards(angles, previous);
    let mirror = unwrap_towards(mirrored, previous);
    if distance(mirror, previous) < distance(direct, previous) {
        mirror
    } else {
        direct
    }
}

/// Each angle shifted by a multiple of 360° to lie within 180° of the matching `previous` one.
fn unwrap_towards(angles: [f32; 3], previous: [f32; 3]) -> [f32; 3] {
    let mut out = angles;
    for (angle, reference) in out.iter_mut().zip(previous) {
        *angle += 360.0 * ((reference - *angle) / 360.0).round();
    }
    out
}

/// Sum of absolute angle differences.
fn distance(a: [f32; 3], b: [f32; 3]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum()
}

/// Unit vector of axis 0 (X), 1 (Y) or 2 (Z).
fn unit_axis(index: usize) -> DVec3 {
    match index {
        0 => DVec3::X,
        1 => DVec3::Y,
        _ => DVec3::Z,
    }
}

/// Row/column access to a rotation matrix.
struct Matrix {
    columns: [[f64; 3]; 3],
}

impl Matrix {
    /// The rotation matrix of `q`.
    fn of(q: DQuat) -> Matrix {
        Matrix {
            columns: DMat3::from_quat(q).to_cols_array_2d(),
        }
    }

    /// Element at `row`, `column` (both 0..3; anything else reads as 0).
    fn at(&self, row: usize, column: usize) -> f64 {
        self.columns
            .get(column)
            .and_then(|col| col.get(row))
            .copied()
            .unwrap_or(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Channel::*;

    const ORDERS: [[Channel; 3]; 6] = [
        [Xrotation, Yrotation, Zrotation],
        [Xrotation, Zrotation, Yrotation],
        [Yrotation, Xrotation, Zrotation],
        [Yrotation, Zrotation, Xrotation],
        [Zrotation, Xrotation, Yrotation],
        [Zrotation, Yrotation, Xrotation],
    ];

    /// Deterministic pseudo-random numbers in [-1, 1).
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        }
    }

    fn assert_same_rotation(a: Quat, b: Quat, context: &str) {
        let dot = a.dot(b).abs();
        assert!(dot >= 1.0 - 1e-6, "{context}: {a:?} vs {b:?} (dot {dot})");
    }

    #[test]
    fn matches_composition_of_axis_rotations() {
        let q = quat_from_euler_degrees([30.0, -45.0, 60.0], [Zrotation, Xrotation, Yrotation]);
        let expected = Quat::from_rotation_z(30f32.to_radians())
            * Quat::from_rotation_x((-45f32).to_radians())
            * Quat::from_rotation_y(60f32.to_radians());
        assert_same_rotation(q, expected, "ZXY");
    }

    #[test]
    fn recovers_angles_away_from_gimbal_lock() {
        for order in ORDERS {
            let angles = [25.0, -40.0, 130.0];
            let back = euler_degrees_from_quat(quat_from_euler_degrees(angles, order), order);
            for (a, b) in angles.iter().zip(back) {
                assert!((a - b).abs() < 1e-3, "{order:?}: {angles:?} vs {back:?}");
            }
        }
    }

    #[test]
    fn round_trips_random_rotations_in_all_orders() {
        let mut rng = Lcg(7);
        for order in ORDERS {
            for _ in 0..2000 {
                let axis =
                    glam::Vec3::new(rng.next(), rng.next(), rng.next()).normalize_or(glam::Vec3::X);
                let q = Quat::from_axis_angle(axis, rng.next() * std::f32::consts::PI);
                let angles = euler_degrees_from_quat(q, order);
                assert!(angles[1].abs() <= 90.0 + 1e-3);
                assert_same_rotation(
                    quat_from_euler_degrees(angles, order),
                    q,
                    &format!("{order:?}"),
                );
            }
        }
    }

    #[test]
    fn round_trips_at_and_near_gimbal_lock() {
        let mut rng = Lcg(11);
        for order in ORDERS {
            for middle in [90.0, -90.0, 89.99, -89.99, 89.9999, 90.0001] {
                for _ in 0..200 {
                    let angles = [rng.next() * 180.0, middle, rng.next() * 180.0];
                    let q = quat_from_euler_degrees(angles, order);
                    let back = euler_degrees_from_quat(q, order);
                    let context = format!("{order:?} {angles:?} -> {back:?}");
                    assert_same_rotation(quat_from_euler_degrees(back, order), q, &context);
                }
            }
        }
    }

    #[test]
    fn gimbal_lock_puts_the_free_angle_first() {
        for order in ORDERS {
            let q = quat_from_euler_degrees([30.0, 90.0, 0.0], order);
            let back = euler_degrees_from_quat(q, order);
            assert!(back[2].abs() < 1e-2, "{order:?}: {back:?}");
            assert!(
                (back[0] - 30.0).abs() < 1e-2 && (back[1] - 90.0).abs() < 1e-2,
                "{order:?}: {back:?}"
            );
        }
    }

    #[test]
    fn identity_gives_zero_angles() {
        for order in ORDERS {
            let angles = euler_degrees_from_quat(Quat::IDENTITY, order);
            assert!(
                angles.iter().all(|a| a.abs() < 1e-6),
                "{order:?}: {angles:?}"
            );
        }
    }

    #[test]
    fn invalid_order_gives_zeros() {
        let q = Quat::from_rotation_x(1.0);
        assert_eq!(
            euler_degrees_from_quat(q, [Xrotation, Xrotation, Zrotation]),
            [0.0; 3]
        );
    }

    #[test]
    fn closest_equivalent_is_same_rotation_and_continuous() {
        let mut rng = Lcg(3);
        for order in ORDERS {
            for _ in 0..500 {
                let angles = [rng.next() * 180.0, rng.next() * 90.0, rng.next() * 180.0];
                let previous = [rng.next() * 720.0, rng.next() * 400.0, rng.next() * 720.0];
                let near = closest_equivalent_euler_degrees(angles, previous);
                let context = format!("{order:?} {angles:?} near {previous:?}");
                assert_same_rotation(
                    quat_from_euler_degrees(near, order),
                    quat_from_euler_degrees(angles, order),
                    &context,
                );
            }
        }
        let near = closest_equivalent_euler_degrees([-179.0, 10.0, 179.0], [179.0, 10.0, -179.0]);
        assert!(
            (near[0] - 181.0).abs() < 1e-3 && (near[2] + 181.0).abs() < 1e-3,
            "{near:?}"
        );
        let mirrored = closest_equivalent_euler_degrees([0.0, 80.0, 0.0], [180.0, 100.0, 180.0]);
        assert!((mirrored[1] - 100.0).abs() < 1e-3, "{mirrored:?}");
    }
}
