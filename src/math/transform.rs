//! Rigid transforms built from a few vectors, in double precision as Mitsuba builds them.

use glam::{DMat4, DVec3, DVec4};

/// Mitsuba's `coordinate_system`: the first tangent of the branchless orthonormal basis
/// around unit `n` (Duff et al. 2017).
fn first_tangent(n: DVec3) -> DVec3 {
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x)
}

/// Mitsuba's `Transform::look_at`: columns left = normalize(cross(up, dir)), cross(dir, left),
/// dir, origin. A zero `up` picks one perpendicular to the view direction. `None` when the
/// result is not finite.
pub fn look_at(origin: DVec3, target: DVec3, up: DVec3) -> Option<DMat4> {
    let dir = (target - origin).normalize();
    let up = if up.length_squared() == 0.0 { first_tangent(dir) } else { up };
    let left = up.cross(dir).normalize();
    let new_up = dir.cross(left);
    let m = DMat4::from_cols(left.extend(0.0), new_up.extend(0.0), dir.extend(0.0), DVec4::from((origin, 1.0)));
    m.is_finite().then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_maps_the_camera_axes_to_the_view() {
        let m = look_at(DVec3::new(1.0, 2.0, 3.0), DVec3::new(1.0, 2.0, -1.0), DVec3::Y).unwrap();
        // The camera looks along +z in its own space, up is +y and left is +x.
        assert!(m.transform_vector3(DVec3::Z).abs_diff_eq(DVec3::NEG_Z, 1e-12));
        assert!(m.transform_vector3(DVec3::Y).abs_diff_eq(DVec3::Y, 1e-12));
        assert!(m.transform_vector3(DVec3::X).abs_diff_eq(DVec3::NEG_X, 1e-12));
        assert!(m.transform_point3(DVec3::ZERO).abs_diff_eq(DVec3::new(1.0, 2.0, 3.0), 1e-12));
    }

    #[test]
    fn look_at_picks_an_up_for_a_zero_one_and_refuses_a_degenerate_view() {
        let m = look_at(DVec3::ZERO, DVec3::new(0.3, -0.5, 0.8), DVec3::ZERO).unwrap();
        let (x, y, z) = (m.x_axis.truncate(), m.y_axis.truncate(), m.z_axis.truncate());
        for (a, b) in [(x, y), (y, z), (z, x)] {
            assert!(a.dot(b).abs() < 1e-12);
        }
        assert!(look_at(DVec3::ONE, DVec3::ONE, DVec3::Y).is_none());
        assert!(look_at(DVec3::ZERO, DVec3::Y, DVec3::Y).is_none());
    }
}
