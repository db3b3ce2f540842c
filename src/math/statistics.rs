//! Comparing distributions: the two-sample Kolmogorov-Smirnov test for samples, and the
//! Jensen-Shannon divergence and Wasserstein-1 distance for histograms. The placement tests
//! and the dataset report's domain-gap figures use them.

/// The Kolmogorov distribution's upper tail, P(K > lambda) = 2 sum_k (-1)^(k-1) exp(-2 k^2 lambda^2).
pub fn kolmogorov_p(lambda: f64) -> f64 {
    let mut p = 0.0;
    for k in 1..=100 {
        let k = k as f64;
        p += 2.0 * (-1.0f64).powf(k - 1.0) * (-2.0 * k * k * lambda * lambda).exp();
    }
    p.clamp(0.0, 1.0)
}

/// The two-sample KS statistic D (largest gap between the empirical CDFs) and its asymptotic
/// p-value, with Stephens' small-sample correction of lambda (Numerical Recipes 14.3). Sorts
/// the inputs. (0, 1) when either sample is empty.
pub fn ks_two_sample(a: &mut [f64], b: &mut [f64]) -> (f64, f64) {
    if a.is_empty() || b.is_empty() {
        return (0.0, 1.0);
    }
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let x = a[i].min(b[j]);
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
        d = d.max((i as f64 / na - j as f64 / nb).abs());
    }
    let ne = (na * nb / (na + nb)).sqrt();
    (d, kolmogorov_p((ne + 0.12 + 0.11 / ne) * d))
}

/// `counts` as probabilities (all zero when the histogram is empty).
pub fn normalized(counts: &[u64]) -> Vec<f64> {
    let n: u64 = counts.iter().sum();
    counts.iter().map(|&c| if n == 0 { 0.0 } else { c as f64 / n as f64 }).collect()
}

/// The Jensen-Shannon divergence of two histograms of the same bins, in bits: 0 for equal
/// distributions, 1 for disjoint ones.
pub fn js_divergence(p: &[u64], q: &[u64]) -> f64 {
    let (p, q) = (normalized(p), normalized(q));
    let kl = |a: &[f64], m: &[f64]| -> f64 {
        a.iter().zip(m).filter(|(a, _)| **a > 0.0).map(|(a, m)| a * (a / m).log2()).sum()
    };
    let m: Vec<f64> = p.iter().zip(&q).map(|(a, b)| 0.5 * (a + b)).collect();
    (0.5 * kl(&p, &m) + 0.5 * kl(&q, &m)).clamp(0.0, 1.0)
}

/// The Wasserstein-1 (earth mover's) distance between two histograms of equal bins of width
/// `bin_width`: the area between their CDFs.
pub fn wasserstein1(p: &[u64], q: &[u64], bin_width: f64) -> f64 {
    let (p, q) = (normalized(p), normalized(q));
    let (mut cp, mut cq, mut w) = (0.0, 0.0, 0.0);
    for (a, b) in p.iter().zip(&q) {
        cp += a;
        cq += b;
        w += (cp - cq).abs() * bin_width;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ks_separates_shifted_samples_and_not_equal_ones() {
        let mut a: Vec<f64> = (0..500).map(|i| (i as f64 * 0.618_034).fract()).collect();
        let mut b: Vec<f64> = (0..400).map(|i| (i as f64 * 0.414_214).fract()).collect();
        let (d, p) = ks_two_sample(&mut a, &mut b);
        assert!(d < 0.05 && p > 0.5, "{d} {p}");
        let mut c: Vec<f64> = b.iter().map(|x| x + 0.2).collect();
        let (d, p) = ks_two_sample(&mut a, &mut c);
        assert!((d - 0.2).abs() < 0.02 && p < 1e-6, "{d} {p}");
    }

    #[test]
    fn histogram_distances_have_their_closed_forms() {
        assert_eq!(js_divergence(&[1, 2, 3], &[2, 4, 6]), 0.0);
        assert!((js_divergence(&[1, 0], &[0, 1]) - 1.0).abs() < 1e-12);
        // Half the mass moved by one bin: W1 = 0.5 bin.
        assert!((wasserstein1(&[2, 0, 0], &[1, 1, 0], 0.1) - 0.05).abs() < 1e-12);
        // All mass moved by two bins.
        assert!((wasserstein1(&[1, 0, 0], &[0, 0, 1], 1.0) - 2.0).abs() < 1e-12);
    }
}
