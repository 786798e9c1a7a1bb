//! Rotation conversions: quaternion, 3x3 matrix, the 6D representation of Zhou et al. 2019
//! ("On the Continuity of Rotation Representations in Neural Networks") and axis-angle.
//!
//! The 6D representation is the first two *columns* of the rotation matrix,
//! `[m00, m10, m20, m01, m11, m21]`; its inverse is Gram-Schmidt orthogonalisation.

use glam::{Mat3, Quat, Vec3};

/// Number of floats in one 6D rotation.
pub const ROT6D_LEN: usize = 6;

/// The 6D representation of a rotation: matrix columns 0 and 1, column-major.
pub fn rot6d_from_quat(q: Quat) -> [f32; 6] {
    rot6d_from_mat3(Mat3::from_quat(q))
}

/// The 6D representation of a rotation matrix.
pub fn rot6d_from_mat3(m: Mat3) -> [f32; 6] {
    [
        m.x_axis.x, m.x_axis.y, m.x_axis.z, m.y_axis.x, m.y_axis.y, m.y_axis.z,
    ]
}

/// The rotation matrix nearest in the Gram-Schmidt sense to a 6D vector.
///
/// Degenerate input (zero or parallel columns, non-finite values) gives the identity
/// rather than NaN, so a bad network output never poisons a pose.
pub fn mat3_from_rot6d(r: &[f32; 6]) -> Mat3 {
    let a = Vec3::new(r[0], r[1], r[2]);
    let b = Vec3::new(r[3], r[4], r[5]);
    let Some(x) = a.try_normalize() else {
        return Mat3::IDENTITY;
    };
    let Some(y) = (b - x * x.dot(b)).try_normalize() else {
        return Mat3::IDENTITY;
    };
    let z = x.cross(y);
    Mat3::from_cols(x, y, z)
}

/// The unit quaternion of a 6D vector (see [`mat3_from_rot6d`]).
pub fn quat_from_rot6d(r: &[f32; 6]) -> Quat {
    Quat::from_mat3(&mat3_from_rot6d(r)).normalize()
}

/// The rotation vector (axis times angle in radians, angle in `[0, pi]`) of a quaternion.
pub fn axis_angle_from_quat(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let sin_half = q.xyz().length();
    if sin_half < 1e-7 {
        return q.xyz() * 2.0;
    }
    let angle = 2.0 * sin_half.atan2(q.w);
    q.xyz() / sin_half * angle
}

/// The quaternion of a rotation vector (axis times angle in radians).
pub fn quat_from_axis_angle(v: Vec3) -> Quat {
    let angle = v.length();
    if angle < 1e-8 {
        return Quat::from_xyzw(v.x * 0.5, v.y * 0.5, v.z * 0.5, 1.0).normalize();
    }
    Quat::from_axis_angle(v / angle, angle)
}

/// The geodesic angle between two rotations, in radians, in `[0, pi]`.
pub fn geodesic_angle(a: Quat, b: Quat) -> f32 {
    let dot = a.dot(b).abs().min(1.0);
    2.0 * dot.acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_rotations() -> Vec<Quat> {
        let mut out = vec![Quat::IDENTITY, Quat::from_rotation_x(std::f32::consts::PI)];
        for i in 0..200 {
            let f = i as f32;
            let axis = Vec3::new((f * 0.37).sin(), (f * 0.91).cos(), (f * 0.13).sin() + 0.1);
            out.push(Quat::from_axis_angle(
                axis.normalize(),
                (f * 0.071) % std::f32::consts::TAU,
            ));
        }
        out
    }

    #[test]
    fn rot6d_round_trip() {
        for q in sample_rotations() {
            let back = quat_from_rot6d(&rot6d_from_quat(q));
            assert!(geodesic_angle(q, back) < 1e-3, "{q:?} -> {back:?}");
        }
    }

    #[test]
    fn rot6d_gram_schmidt_projects_noisy_input() {
        let q = Quat::from_rotation_z(0.7);
        let mut r = rot6d_from_quat(q);
        for (i, v) in r.iter_mut().enumerate() {
            *v = *v * 1.7 + 0.01 * (i as f32 - 2.5);
        }
        let m = mat3_from_rot6d(&r);
        assert!((m.determinant() - 1.0).abs() < 1e-5);
        assert!(m.x_axis.dot(m.y_axis).abs() < 1e-6);
        assert!(geodesic_angle(Quat::from_mat3(&m), q) < 0.05);
    }

    #[test]
    fn rot6d_degenerate_is_identity() {
        assert_eq!(mat3_from_rot6d(&[0.0; 6]), Mat3::IDENTITY);
        assert_eq!(
            mat3_from_rot6d(&[1.0, 0.0, 0.0, 2.0, 0.0, 0.0]),
            Mat3::IDENTITY
        );
        assert_eq!(
            mat3_from_rot6d(&[f32::NAN, 0.0, 0.0, 0.0, 1.0, 0.0]),
            Mat3::IDENTITY
        );
    }

    #[test]
    fn rot6d_is_first_two_columns() {
        let m = Mat3::from_rotation_y(0.5);
        let r = rot6d_from_mat3(m);
        assert_eq!(&r[0..3], &m.col(0).to_array());
        assert_eq!(&r[3..6], &m.col(1).to_array());
    }

    #[test]
    fn axis_angle_round_trip() {
        for q in sample_rotations() {
            let back = quat_from_axis_angle(axis_angle_from_quat(q));
            assert!(geodesic_angle(q, back) < 1e-3);
        }
        let v = axis_angle_from_quat(Quat::from_rotation_x(0.25));
        assert!((v - Vec3::new(0.25, 0.0, 0.0)).length() < 1e-6);
    }

    #[test]
    fn matrix_quat_agree() {
        for q in sample_rotations() {
            let m = Mat3::from_quat(q);
            let v = Vec3::new(0.3, -0.2, 0.9);
            assert!((m * v - q * v).length() < 1e-5);
        }
    }
}
