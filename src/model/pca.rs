//! Principal component analysis of stacked vectors (vertex and joint positions for the shape
//! space, texel colours for the texture space), as DynaDog builds both of its spaces.
//!
//! With n samples of dimension d >> n, the components come from the n x n Gram matrix of the
//! centred samples (its eigenvectors v give components X^T v / sqrt(lambda)), so a texture
//! space of 12 atlases of 512^2 x 3 texels costs a 12 x 12 eigenproblem.
//!
//! Coefficients are in units of standard deviations: a sample is `mean + sum_i beta_i
//! stddev_i u_i` with orthonormal components u_i, so the paper's E is `[stddev_i u_i]` and
//! beta ~ N(0, 1) per component reproduces the training set's spread.

use nalgebra::{DMatrix, SymmetricEigen};

/// A fitted linear space.
#[derive(Clone, Debug, PartialEq)]
pub struct Pca {
    /// Mean sample.
    pub mean: Vec<f32>,
    /// Orthonormal components, largest variance first.
    pub components: Vec<Vec<f32>>,
    /// Standard deviation of the training samples along each component.
    pub stddev: Vec<f32>,
    /// Fraction of the total variance along each component.
    pub explained: Vec<f32>,
}

impl Pca {
    /// Fits the space of `samples` (all of one length), keeping at most `max_components`
    /// components (and never those of zero variance).
    pub fn fit(samples: &[Vec<f32>], max_components: usize) -> Self {
        let n = samples.len();
        let d = samples.first().map_or(0, |s| s.len());
        assert!(samples.iter().all(|s| s.len() == d), "samples of different lengths");
        let mut mean = vec![0.0f64; d];
        for s in samples {
            for (m, &x) in mean.iter_mut().zip(s) {
                *m += x as f64;
            }
        }
        for m in &mut mean {
            *m /= n.max(1) as f64;
        }
        let centred: Vec<Vec<f64>> =
            samples.iter().map(|s| s.iter().zip(&mean).map(|(&x, &m)| x as f64 - m).collect()).collect();
        let gram = DMatrix::from_fn(n, n, |i, j| dot(&centred[i], &centred[j]));
        let eig = SymmetricEigen::new(gram);
        let mut order: Vec<usize> = (0..n).collect();
        // Largest first; ties by index, so the order never depends on the solver's.
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]).then(a.cmp(&b)));
        let total: f64 = eig.eigenvalues.iter().map(|l| l.max(0.0)).sum();
        let scale = eig.eigenvalues.iter().map(|l| l.abs()).fold(0.0, f64::max).max(1e-300);
        let (mut components, mut stddev, mut explained) = (Vec::new(), Vec::new(), Vec::new());
        for &k in order.iter().take(max_components) {
            let lambda = eig.eigenvalues[k];
            if lambda <= 1e-10 * scale {
                break;
            }
            let v = eig.eigenvectors.column(k);
            let mut u = vec![0.0f64; d];
            for (i, c) in centred.iter().enumerate() {
                for (uj, &x) in u.iter_mut().zip(c) {
                    *uj += v[i] * x;
                }
            }
            let norm = dot(&u, &u).sqrt();
            // A fixed sign: the largest entry positive.
            let big = u.iter().copied().fold(0.0f64, |a, x| if x.abs() > a.abs() { x } else { a });
            let sign = if big < 0.0 { -1.0 } else { 1.0 };
            components.push(u.iter().map(|x| (sign * x / norm) as f32).collect());
            stddev.push((lambda / (n.max(2) - 1) as f64).sqrt() as f32);
            explained.push((lambda / total) as f32);
        }
        Self { mean: mean.iter().map(|&m| m as f32).collect(), components, stddev, explained }
    }

    /// `mean + sum_i beta_i stddev_i u_i` for coefficients in standard deviations (missing
    /// coefficients are zero).
    pub fn synthesize(&self, beta: &[f32]) -> Vec<f32> {
        let mut out = self.mean.clone();
        for ((u, &s), &b) in self.components.iter().zip(&self.stddev).zip(beta) {
            let w = b * s;
            if w != 0.0 {
                for (o, &x) in out.iter_mut().zip(u) {
                    *o += w * x;
                }
            }
        }
        out
    }

    /// The coefficients (in standard deviations) of the projection of `x` onto the space.
    pub fn project(&self, x: &[f32]) -> Vec<f32> {
        self.components
            .iter()
            .zip(&self.stddev)
            .map(|(u, &s)| {
                let p: f64 =
                    u.iter().zip(x.iter().zip(&self.mean)).map(|(&u, (&x, &m))| u as f64 * (x - m) as f64).sum();
                (p / s as f64) as f32
            })
            .collect()
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples() -> Vec<Vec<f32>> {
        // 6 samples in 40 dimensions spanning a 3-dimensional affine subspace.
        let basis: Vec<Vec<f32>> =
            (0..3).map(|k| (0..40).map(|i| ((i * (k + 2)) as f32 * 0.37).sin()).collect()).collect();
        let coeffs =
            [[1.0, 0.2, -0.5], [-0.3, 1.1, 0.4], [0.8, -0.9, 0.1], [0.0, 0.3, 0.9], [-1.2, 0.1, -0.2], [0.5, 0.5, 0.5]];
        coeffs
            .iter()
            .map(|c| (0..40).map(|i| 0.25 + c.iter().zip(&basis).map(|(a, b)| a * b[i]).sum::<f32>()).collect())
            .collect()
    }

    #[test]
    fn reconstructs_every_training_sample_and_is_orthonormal() {
        let s = samples();
        let pca = Pca::fit(&s, 10);
        assert_eq!(pca.components.len(), 3, "rank of the data");
        let total: f32 = pca.explained.iter().sum();
        assert!((total - 1.0).abs() < 1e-5);
        assert!(pca.explained.windows(2).all(|w| w[0] >= w[1]));
        for (i, a) in pca.components.iter().enumerate() {
            for (j, b) in pca.components.iter().enumerate() {
                let d: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                assert!((d - if i == j { 1.0 } else { 0.0 }).abs() < 1e-5);
            }
        }
        for x in &s {
            let y = pca.synthesize(&pca.project(x));
            assert!(x.iter().zip(&y).all(|(a, b)| (a - b).abs() < 1e-4));
        }
        // Coefficients of the training set have unit variance per component.
        for k in 0..3 {
            let var: f32 = s.iter().map(|x| pca.project(x)[k].powi(2)).sum::<f32>() / (s.len() - 1) as f32;
            assert!((var - 1.0).abs() < 1e-3, "{var}");
        }
        assert_eq!(pca.synthesize(&[]), pca.mean);
    }

    #[test]
    fn truncation_keeps_the_largest_components() {
        let s = samples();
        let all = Pca::fit(&s, 10);
        let two = Pca::fit(&s, 2);
        assert_eq!(two.components, all.components[..2].to_vec());
        assert_eq!(Pca::fit(&s, 10), all, "deterministic");
    }
}
