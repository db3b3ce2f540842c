//! Statistics, in one place for the library and its tests: comparing distributions (the one-
//! and two-sample Kolmogorov-Smirnov tests for samples, the Jensen-Shannon divergence and
//! Wasserstein-1 distance for histograms), the normal distribution (erfc, CDF, quantiles) and
//! the incomplete gamma function behind chi-square tests. The dataset report's domain-gap
//! figures, the placement tests, the BSDF sampling tests and the Mitsuba cross-check use them.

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

/// The one-sample KS statistic D of `xs` against the continuous `cdf`, and its asymptotic
/// p-value with Stephens' correction (Numerical Recipes 14.3). Sorts `xs`.
pub fn ks_one_sample(xs: &mut [f64], cdf: impl Fn(f64) -> f64) -> (f64, f64) {
    xs.sort_by(f64::total_cmp);
    let n = xs.len() as f64;
    let d = xs
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max((f - (i + 1) as f64 / n).abs())
        })
        .fold(0.0f64, f64::max);
    (d, kolmogorov_p((n.sqrt() + 0.12 + 0.11 / n.sqrt()) * d))
}

/// Complementary error function, fractional error below 1.2e-7 everywhere (Chebyshev fit,
/// Numerical Recipes' `erfcc`).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.26551223
            + t * (1.00002368
                + t * (0.37409196
                    + t * (0.09678418
                        + t * (-0.18628806
                            + t * (0.27886807
                                + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
            .exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}

/// The standard normal distribution's CDF, from [`erfc`].
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// The z with P(Z > z) = p for a standard normal Z (0 < p < 1), by bisection.
pub fn normal_upper_quantile(p: f64) -> f64 {
    assert!(p > 0.0 && p < 1.0, "probability {p} out of (0, 1)");
    let tail = |z: f64| 0.5 * erfc(z / std::f64::consts::SQRT_2);
    let (mut lo, mut hi) = (-40.0, 40.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// ln Gamma(x) for x > 0 (Lanczos).
pub fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 6] = [
        76.180_091_729_471_46,
        -86.505_320_329_416_77,
        24.014_098_240_830_91,
        -1.231_739_572_450_155,
        0.120_865_097_386_617_9e-2,
        -0.539_523_938_495_3e-5,
    ];
    let tmp = x + 5.5 - (x + 0.5) * (x + 5.5).ln();
    let mut ser = 1.000_000_000_190_015;
    for (k, c) in C.iter().enumerate() {
        ser += c / (x + 1.0 + k as f64);
    }
    -tmp + (2.506_628_274_631_000_5 * ser / x).ln()
}

/// The upper regularised incomplete gamma function Q(a, x) (Numerical Recipes 6.2); the
/// chi-square distribution's survival function is Q(dof / 2, chi2 / 2).
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        // Series for P, Q = 1 - P.
        let (mut ap, mut del) = (a, 1.0 / a);
        let mut sum = del;
        for _ in 0..100_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        // Continued fraction (modified Lentz).
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..100_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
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

    #[test]
    fn normal_tail_functions_have_their_tabulated_values() {
        assert!((normal_upper_quantile(0.025) - 1.959964).abs() < 1e-4);
        assert!((normal_upper_quantile(1e-6) - 4.753424).abs() < 1e-3);
        assert!((normal_upper_quantile(0.5)).abs() < 1e-6);
        assert!((erfc(0.0) - 1.0).abs() < 1e-7);
        assert!((normal_cdf(1.959964) - 0.975).abs() < 1e-6);
        assert!((normal_cdf(-1.0) - 0.158_655_254).abs() < 1e-6);
    }

    #[test]
    fn gamma_q_matches_chi_square_tables() {
        // chi-square survival: 1 dof at 3.841 -> 0.05; 10 dof at 23.209 -> 0.01.
        assert!((gamma_q(0.5, 3.841 / 2.0) - 0.05).abs() < 1e-3);
        assert!((gamma_q(5.0, 23.209 / 2.0) - 0.01).abs() < 1e-4);
        assert!((gamma_q(500.0, 500.0) - 0.494).abs() < 0.01);
        assert!((ln_gamma(5.0) - 24.0f64.ln()).abs() < 1e-9);
    }

    #[test]
    fn ks_one_sample_accepts_its_own_distribution_and_rejects_a_shifted_one() {
        let mut u: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.618_034).fract()).collect();
        let (d, p) = ks_one_sample(&mut u, |x| x.clamp(0.0, 1.0));
        assert!(d < 0.01 && p > 0.9, "{d} {p}");
        let mut shifted: Vec<f64> = u.iter().map(|x| (x + 0.1).min(1.0)).collect();
        let (d, p) = ks_one_sample(&mut shifted, |x| x.clamp(0.0, 1.0));
        assert!((d - 0.1).abs() < 0.01 && p < 1e-6, "{d} {p}");
    }
}
