//! Where the rendered dog goes in the frame, as DynaDog+T places it: among the real boxes whose
//! size is within +-10% of the dog's box, fit a Gaussian to their centres, draw a centre cp,
//! and move the dog so that its box is centred on cp; where that would push part of the dog
//! out of the frame, the move is kept to the other axis only.

use super::prior::BoxPrior;
use crate::math::sampling::standard_normal;
use glam::{Vec2, Vec4};
use rand::RngExt;

/// A 2D Gaussian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gaussian2 {
    /// Mean.
    pub mean: Vec2,
    /// Covariance (xx, xy, yx, yy).
    pub cov: Vec4,
}

/// Relative size tolerance of the paper (+-10%).
pub const SIZE_TOLERANCE: f32 = 0.10;
/// Fewest boxes a Gaussian is fitted to; with fewer matches the tolerance is doubled until
/// there are enough (documented deviation: the paper does not say what it does then).
pub const MIN_MATCHES: usize = 5;

impl Gaussian2 {
    /// Mean and (unbiased) covariance of `points` (at least 2).
    pub fn fit(points: &[Vec2]) -> Self {
        let n = points.len().max(1) as f32;
        let mean = points.iter().copied().sum::<Vec2>() / n;
        let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
        for p in points {
            let d = *p - mean;
            xx += d.x * d.x;
            xy += d.x * d.y;
            yy += d.y * d.y;
        }
        let k = (points.len() as f32 - 1.0).max(1.0);
        Self { mean, cov: Vec4::new(xx / k, xy / k, xy / k, yy / k) }
    }

    /// A draw, by the Cholesky factor of the covariance.
    pub fn sample<R: RngExt>(&self, rng: &mut R) -> Vec2 {
        let z = Vec2::new(standard_normal(rng), standard_normal(rng));
        let a = self.cov.x.max(0.0).sqrt();
        let b = if a > 0.0 { self.cov.y / a } else { 0.0 };
        let c = (self.cov.w - b * b).max(0.0).sqrt();
        self.mean + Vec2::new(a * z.x, b * z.x + c * z.y)
    }
}

/// The Gaussian of the centres of the prior's boxes whose area is within the tolerance of
/// `area` (fractions of the image); `None` if the prior has fewer than two boxes.
pub fn centre_distribution(prior: &BoxPrior, area: f32) -> Option<Gaussian2> {
    let mut tol = SIZE_TOLERANCE;
    loop {
        let matches: Vec<Vec2> = prior
            .records
            .iter()
            .filter(|r| (r.area() - area).abs() <= tol * area)
            .map(|r| Vec2::new(r.cx, r.cy))
            .collect();
        if matches.len() >= MIN_MATCHES.min(prior.records.len()) && matches.len() >= 2 {
            return Some(Gaussian2::fit(&matches));
        }
        if tol > 1e3 {
            return None;
        }
        tol *= 2.0;
    }
}

/// An axis-aligned box in normalised image coordinates (0..1, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Top-left corner.
    pub min: Vec2,
    /// Bottom-right corner.
    pub max: Vec2,
}

impl Rect {
    /// The box's centre.
    pub fn centre(&self) -> Vec2 {
        (self.min + self.max) / 2.0
    }
}

/// The shift (in normalised image units) that centres `dog` on `cp`, keeping the dog in the
/// frame: on an axis where the aligned box would leave \[0, 1\], that axis does not move.
pub fn placement_shift(dog: Rect, cp: Vec2) -> Vec2 {
    let mut d = cp - dog.centre();
    let (lo, hi) = (dog.min + d, dog.max + d);
    if lo.x < 0.0 || hi.x > 1.0 {
        d.x = 0.0;
    }
    if lo.y < 0.0 || hi.y > 1.0 {
        d.y = 0.0;
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::placement::prior::BoxRecord;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    fn prior() -> BoxPrior {
        // Small boxes on the left, big ones in the middle.
        let mut records = Vec::new();
        for i in 0..50 {
            let t = i as f32 / 50.0;
            records.push(BoxRecord { w: 0.1, h: 0.1, cx: 0.2 + 0.02 * t, cy: 0.5 + 0.04 * (t - 0.5) });
            records.push(BoxRecord { w: 0.5, h: 0.6, cx: 0.5 + 0.02 * (t - 0.5), cy: 0.55 });
        }
        BoxPrior { records, source: "test".into() }
    }

    #[test]
    fn centres_come_from_boxes_of_similar_size() {
        let p = prior();
        let small = centre_distribution(&p, 0.0105).unwrap();
        assert!((small.mean - Vec2::new(0.21, 0.5)).length() < 0.01);
        let big = centre_distribution(&p, 0.29).unwrap();
        assert!((big.mean - Vec2::new(0.5, 0.55)).length() < 0.01);
        // A size with no match within 10% widens the window until there are enough.
        assert!(centre_distribution(&p, 0.06).is_some());
        let mut rng = Pcg64::seed_from_u64(1);
        let draws: Vec<Vec2> = (0..4000).map(|_| small.sample(&mut rng)).collect();
        let refit = Gaussian2::fit(&draws);
        assert!((refit.mean - small.mean).length() < 0.002);
        assert!((refit.cov - small.cov).abs().max_element() < 0.1 * small.cov.abs().max_element());
    }

    #[test]
    fn the_move_stays_in_frame_by_dropping_an_axis() {
        let dog = Rect { min: Vec2::new(0.3, 0.3), max: Vec2::new(0.7, 0.7) };
        assert!((placement_shift(dog, Vec2::new(0.6, 0.4)) - Vec2::new(0.1, -0.1)).length() < 1e-6);
        // Centring at x = 0.1 would push it off the left edge: only y moves.
        let d = placement_shift(dog, Vec2::new(0.1, 0.6));
        assert!(d.x == 0.0 && (d.y - 0.1).abs() < 1e-6);
        assert_eq!(placement_shift(dog, Vec2::new(0.1, 0.95)), Vec2::ZERO);
    }
}
