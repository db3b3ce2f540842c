//! theta_root: the random orientation of the whole dog. DynaDog+T constrains it "to result in a
//! mostly upright position"; we draw a uniform heading (yaw about +Y) and small pitch and roll from
//! zero-mean normal distributions truncated at a maximum tilt, so a dog may stand on a gentle slope
//! or lean a little but never tips over.

use std::f32::consts::TAU;

use crate::math::sampling::box_muller;
use glam::{Affine3A, EulerRot, Quat, Vec3};
use rand::{Rng, RngExt};

/// A root orientation: heading, then pitch and roll (radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootOrientation {
    /// Heading about +Y, in [0, 2 pi); 0 faces +Z, positive turns toward +X (the dog's left).
    pub yaw: f32,
    /// Pitch about the dog's left-right axis; positive lowers the nose.
    pub pitch: f32,
    /// Roll about the dog's long axis; positive lifts the left side.
    pub roll: f32,
}

impl RootOrientation {
    /// The rotation: `yaw(Y) * pitch(X) * roll(Z)`, i.e. tilt the dog in its own frame, then turn it.
    pub fn quat(&self) -> Quat {
        Quat::from_euler(EulerRot::YXZ, self.yaw, self.pitch, self.roll)
    }

    /// The rotation as a transform about the model origin (the ground point under the dog), then
    /// moved by `translation` (d_root).
    pub fn transform(&self, translation: Vec3) -> Affine3A {
        Affine3A::from_rotation_translation(self.quat(), translation)
    }
}

/// Draws [`RootOrientation`]s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootSampler {
    /// Standard deviation of the pitch, degrees.
    pub pitch_sigma_deg: f32,
    /// Standard deviation of the roll, degrees.
    pub roll_sigma_deg: f32,
    /// Pitch and roll are each redrawn until within this many degrees of zero.
    pub max_tilt_deg: f32,
}

impl Default for RootSampler {
    /// Sigma 3 degrees for pitch and roll, truncated at 8 degrees (about 2.7 sigma): enough to
    /// break the exactly-level look of every dog, small enough that all four paws still touch
    /// a nearly flat ground.
    fn default() -> Self {
        Self { pitch_sigma_deg: 3.0, roll_sigma_deg: 3.0, max_tilt_deg: 8.0 }
    }
}

impl RootSampler {
    /// One orientation, from `rng` only (the same RNG state gives the same orientation).
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> RootOrientation {
        let yaw = rng.random::<f32>() * TAU;
        let pitch = truncated_normal(rng, self.pitch_sigma_deg, self.max_tilt_deg).to_radians();
        let roll = truncated_normal(rng, self.roll_sigma_deg, self.max_tilt_deg).to_radians();
        RootOrientation { yaw, pitch, roll }
    }
}

/// A zero-mean normal deviate with standard deviation `sigma`, redrawn while outside
/// `[-limit, limit]` (after a bounded number of tries it is clamped, which keeps the number of
/// random numbers used finite even for a silly limit).
fn truncated_normal<R: Rng + ?Sized>(rng: &mut R, sigma: f32, limit: f32) -> f32 {
    let sigma = sigma.max(0.0);
    let limit = limit.max(0.0);
    let mut x = 0.0;
    for _ in 0..32 {
        // 1 - u keeps the logarithm finite.
        let u1 = 1.0 - rng.random::<f64>();
        let u2 = rng.random::<f64>();
        x = box_muller(u1, u2) as f32 * sigma;
        if x.abs() <= limit {
            return x;
        }
    }
    x.clamp(-limit, limit)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg32;

    #[test]
    fn orientations_are_deterministic_upright_and_cover_all_headings() {
        let s = RootSampler::default();
        let draw = |seed| {
            let mut rng = Pcg32::seed_from_u64(seed);
            (0..4000).map(|_| s.sample(&mut rng)).collect::<Vec<_>>()
        };
        let a = draw(7);
        assert_eq!(a, draw(7));
        assert_ne!(a, draw(8));
        let max = 8f32.to_radians() + 1e-6;
        assert!(a.iter().all(|o| o.pitch.abs() <= max && o.roll.abs() <= max));
        // Up stays within the tilt of vertical.
        assert!(a.iter().all(|o| (o.quat() * Vec3::Y).y >= (2.0 * max).cos()));
        // Headings fill the circle: every 30-degree bin is used about equally.
        let mut bins = [0usize; 12];
        for o in &a {
            bins[((o.yaw / TAU * 12.0) as usize).min(11)] += 1;
        }
        assert!(bins.iter().all(|&b| (250..420).contains(&b)), "{bins:?}");
        // The spread of the tilt matches sigma (3 degrees, barely truncated at 8).
        let var = a.iter().map(|o| o.pitch.to_degrees().powi(2)).sum::<f32>() / a.len() as f32;
        assert!((var.sqrt() - 3.0).abs() < 0.2, "pitch sd {}", var.sqrt());
    }

    #[test]
    fn pitch_and_roll_mean_what_they_say() {
        let nose_down = RootOrientation { yaw: 0.0, pitch: 0.2, roll: 0.0 }.quat() * Vec3::Z;
        assert!(nose_down.y < -0.19);
        let left_up = RootOrientation { yaw: 0.0, pitch: 0.0, roll: 0.2 }.quat() * Vec3::X;
        assert!(left_up.y > 0.19);
        let turned = RootOrientation { yaw: 0.5, pitch: 0.0, roll: 0.0 }.quat() * Vec3::Z;
        assert!(turned.x > 0.47);
        let t = RootOrientation { yaw: 0.0, pitch: 0.0, roll: 0.0 }.transform(Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(t.transform_point3(Vec3::ZERO), Vec3::new(1.0, 2.0, 3.0));
        // A zero sigma gives an exactly level dog.
        let level = RootSampler { pitch_sigma_deg: 0.0, roll_sigma_deg: 0.0, max_tilt_deg: 8.0 };
        let o = level.sample(&mut Pcg32::seed_from_u64(1));
        assert_eq!((o.pitch, o.roll), (0.0, 0.0));
    }
}
