//! Test helpers for BSDF lobes, for every lobe's tests (the microfacet ones included).
//!
//! [`check_lobe`] is Mitsuba's chi-square test (`mitsuba/python/chi2.py`): the sphere of
//! directions is cut into cells of equal solid angle (uniform in `cos theta` and `phi`),
//! a million directions drawn with `sample_local` are counted per cell, and the counts are
//! compared with what the lobe's `pdf` integrates to over each cell (by a midpoint rule
//! on a sub-grid). Cells expecting fewer than 5 samples are pooled into one, as Mitsuba
//! does, and the test fails when Pearson's statistic is less likely than `1e-4` under
//! the chi-square distribution. It also checks that every sample's `weight` and `pdf`
//! are what `eval` and `pdf` give for its direction, so the three cannot drift apart.
//!
//! [`furnace`] is the directional albedo by sampling (the mean of `weight`), and
//! [`quadrature_albedo`] the same integral of `f cos` by quadrature, independent of the
//! sampling code.

use super::bsdf::Lobe;
use crate::math::Vec3;
use crate::test_rng::Rng;
use glam::Vec2;
use std::f64::consts::PI;

/// Cells in `cos theta` (over [-1, 1]) and in `phi`.
const CELLS_Z: usize = 40;
const CELLS_PHI: usize = 80;
/// Directions drawn per test.
const SAMPLES: usize = 1_000_000;
/// Cells expecting fewer samples than this are pooled.
const MIN_EXPECTED: f64 = 5.0;
/// The significance below which the test fails.
const SIGNIFICANCE: f64 = 1e-4;

fn cell_of(w: Vec3) -> usize {
    let z = ((w.z as f64 + 1.0) * 0.5 * CELLS_Z as f64) as usize;
    let mut phi = (w.y as f64).atan2(w.x as f64);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    let p = (phi / (2.0 * PI) * CELLS_PHI as f64) as usize;
    z.min(CELLS_Z - 1) * CELLS_PHI + p.min(CELLS_PHI - 1)
}

fn direction(z: f64, phi: f64) -> Vec3 {
    let s = (1.0 - z * z).max(0.0).sqrt();
    Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32)
}

/// Chi-square test of `lobe.sample_local` against `lobe.pdf` for local `wo`, after
/// checking each sample's `pdf` and `weight` against `pdf` and `eval`.
pub(crate) fn check_lobe(lobe: &Lobe, wo: Vec3) {
    let mut rng = Rng(0x0bad_5eed);
    for _ in 0..10_000 {
        let (uc, u) = (rng.next(), Vec2::new(rng.next(), rng.next()));
        let Some(s) = lobe.sample_local(wo, uc, u) else { continue };
        let pdf = lobe.pdf(wo, s.wi);
        assert!(
            (pdf - s.pdf).abs() <= 1e-3 * pdf.max(1e-3),
            "{lobe:?}: sample pdf {} vs pdf {pdf}",
            s.pdf
        );
        let weight = lobe.eval(wo, s.wi) * (s.wi.z.abs() / s.pdf);
        assert!(
            (weight - s.weight).abs().max_element() <= 1e-3 * weight.max_element().max(1e-3),
            "{lobe:?}: sample weight {} vs f cos / pdf {weight}",
            s.weight
        );
    }
    chi2_test(
        |uc, u| lobe.sample_local(wo, uc, u).map(|s| s.wi),
        |wi| lobe.pdf(wo, wi),
        &format!("{lobe:?} at wo {wo}"),
    );
}

/// Pearson's chi-square test of the directions `sample` draws against the density `pdf`
/// (over the sphere, in solid angle); panics with `label` when they disagree.
pub(crate) fn chi2_test(
    sample: impl Fn(f32, Vec2) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f32,
    label: &str,
) {
    let mut rng = Rng(0x2545_f491);
    let mut observed = vec![0f64; CELLS_Z * CELLS_PHI];
    for _ in 0..SAMPLES {
        let uc = rng.next();
        let u = Vec2::new(rng.next(), rng.next());
        if let Some(wi) = sample(uc, u) {
            observed[cell_of(wi)] += 1.0;
        }
    }
    // Expected counts: the pdf integrated over each cell on a 6 x 6 midpoint grid.
    let sub = 6;
    let (dz, dphi) = (2.0 / CELLS_Z as f64, 2.0 * PI / CELLS_PHI as f64);
    let mut expected = vec![0f64; CELLS_Z * CELLS_PHI];
    for i in 0..CELLS_Z {
        for j in 0..CELLS_PHI {
            let mut sum = 0.0;
            for a in 0..sub {
                for b in 0..sub {
                    let z = -1.0 + (i as f64 + (a as f64 + 0.5) / sub as f64) * dz;
                    let phi = (j as f64 + (b as f64 + 0.5) / sub as f64) * dphi;
                    sum += pdf(direction(z, phi)) as f64;
                }
            }
            expected[i * CELLS_PHI + j] = sum / (sub * sub) as f64 * dz * dphi * SAMPLES as f64;
        }
    }
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pooled_obs, mut pooled_exp) = (0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e < MIN_EXPECTED {
            pooled_obs += o;
            pooled_exp += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pooled_exp > 0.0 {
        chi2 += (pooled_obs - pooled_exp).powi(2) / pooled_exp;
        dof += 1;
    }
    let dof = dof.saturating_sub(1).max(1);
    let p = gamma_q(dof as f64 / 2.0, chi2 / 2.0);
    assert!(
        p >= SIGNIFICANCE,
        "{label}: chi2 = {chi2:.1} with {dof} degrees of freedom, p = {p:.2e}"
    );
}

/// The directional albedo for local `wo` by sampling: the mean `weight` (red channel) of
/// 250 000 stratified samples.
pub(crate) fn furnace(lobe: &Lobe, wo: Vec3) -> f32 {
    let n = 500;
    let mut rng = Rng(0x9e37_79b9);
    let mut sum = 0f64;
    for i in 0..n {
        for j in 0..n {
            let u = Vec2::new((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            if let Some(s) = lobe.sample_local(wo, rng.next(), u) {
                sum += s.weight.x as f64;
            }
        }
    }
    (sum / (n * n) as f64) as f32
}

/// The directional albedo `integral of f |cos| dw` over the sphere, by the midpoint rule
/// on a 600 x 600 grid in (cos theta, phi).
pub(crate) fn quadrature_albedo(lobe: &Lobe, wo: Vec3) -> f32 {
    let n = 600;
    let (dz, dphi) = (2.0 / n as f64, 2.0 * PI / n as f64);
    let mut sum = 0f64;
    for i in 0..n {
        for j in 0..n {
            let z = -1.0 + (i as f64 + 0.5) * dz;
            let wi = direction(z, (j as f64 + 0.5) * dphi);
            sum += lobe.eval(wo, wi).x as f64 * z.abs() * dz * dphi;
        }
    }
    sum as f32
}

/// ln Gamma(x) for x > 0 (Lanczos, g = 7, 9 terms).
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised upper incomplete gamma function Q(a, x) = 1 - P(a, x): the chi-square
/// tail probability of `2x` with `2a` degrees of freedom (Numerical Recipes' `gammq`).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = (-x + a * x.ln() - ln_gamma(a)).exp();
    if x < a + 1.0 {
        // The series for P.
        let (mut sum, mut term, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000 {
            ap += 1.0;
            term *= x / ap;
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * front
    } else {
        // Lentz's continued fraction for Q.
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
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
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-15 {
                break;
            }
        }
        front * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chi_square_tail_matches_known_values() {
        // With 2 degrees of freedom the tail is exp(-chi2 / 2).
        assert!((gamma_q(1.0, 3.0) - (-3.0f64).exp()).abs() < 1e-12);
        // 10 degrees of freedom, chi2 = 18.307: the 5% critical value.
        assert!((gamma_q(5.0, 18.307 / 2.0) - 0.05).abs() < 1e-4);
        // 100 degrees of freedom, chi2 = 135.807: the 1% critical value.
        assert!((gamma_q(50.0, 135.807 / 2.0) - 0.01).abs() < 1e-4);
        assert!((ln_gamma(5.0) - 24f64.ln()).abs() < 1e-12);
    }

    #[test]
    #[should_panic(expected = "chi2 =")]
    fn sampling_that_disagrees_with_its_pdf_fails() {
        // Phong's lobe sampled for exponent 10, its pdf claimed for exponent 14.
        let (sampled, claimed) = (phong(10.0), phong(14.0));
        let wo = Vec3::new(0.3, 0.0, 0.954).normalize();
        chi2_test(
            |uc, u| sampled.sample_local(wo, uc, u).map(|s| s.wi),
            |wi| claimed.pdf(wo, wi),
            "phong 10 vs 14",
        );
    }

    #[test]
    fn the_same_lobe_passes() {
        let lobe = phong(10.0);
        let wo = Vec3::new(0.3, 0.0, 0.954).normalize();
        chi2_test(|uc, u| lobe.sample_local(wo, uc, u).map(|s| s.wi), |wi| lobe.pdf(wo, wi), "ok");
    }

    fn phong(exponent: f32) -> Lobe {
        Lobe::Phong { albedo: glam::Vec3A::ZERO, specular: glam::Vec3A::ONE, exponent }
    }
}
