//! Checks of the GGX lobes against values that do not come from the code under test:
//! numerical integrals of the closed forms, the chi-square test of sampling against the
//! pdf (as Mitsuba's `chi2` test), Fresnel's R0, and reciprocity.

use super::*;
use crate::test_rng::Rng;
use std::f64::consts::PI as PI64;

fn dir(theta_deg: f32, phi_deg: f32) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
}

/// `integral_{hemisphere} g(w) dw` by the midpoint rule in (theta, phi), with `nt`
/// steps in theta over [t0, t1] (radians).
fn integrate(t0: f64, t1: f64, nt: usize, np: usize, mut g: impl FnMut(Vec3) -> f64) -> f64 {
    let (dt, dp) = ((t1 - t0) / nt as f64, 2.0 * PI64 / np as f64);
    let mut sum = 0.0;
    for i in 0..nt {
        let t = t0 + (i as f64 + 0.5) * dt;
        let (st, ct) = t.sin_cos();
        for j in 0..np {
            let p = (j as f64 + 0.5) * dp;
            let w = Vec3::new((st * p.cos()) as f32, (st * p.sin()) as f32, ct as f32);
            sum += g(w) * st * dt * dp;
        }
    }
    sum
}

#[test]
fn d_is_normalised_over_projected_area() {
    for alpha in [0.05f32, 0.2, 0.5, 1.0] {
        // integral D(m) cos(m) dm = 1, the definition of a normal distribution.
        let s = integrate(0.0, PI64 / 2.0, 20000, 4, |m| ggx_d(m, alpha) as f64 * m.z as f64);
        assert!((s - 1.0).abs() < 2e-3, "alpha {alpha}: {s}");
    }
    // The closed form at the pole: 1 / (pi alpha^2).
    assert!((ggx_d(Vec3::Z, 0.5) - 1.0 / (PI * 0.25)).abs() < 1e-5);
}

#[test]
fn d_keeps_its_precision_down_to_the_narrowest_lobe() {
    // Against D written in f64 in pbrt's form, 1 / (pi a^2 cos^4 (1 + tan^2 / a^2)^2),
    // from the micro normal's angle: the f32 form once rounded `a^2 - 1` to -1 at these
    // alphas, so that D was infinite at the pole and off by orders of magnitude near it.
    for alpha in [MIN_ALPHA, 2e-4, 1e-3, 1e-2] {
        let a2 = alpha as f64 * alpha as f64;
        for theta in [0.0f64, 1e-5, 1e-4, 3e-4, 1e-3, 1e-2, 0.1, 1.0] {
            let (st, ct) = theta.sin_cos();
            let m = Vec3::new(st as f32, 0.0, ct as f32);
            // The f32 micro normal's own angle, so the reference sees the same vector.
            let (x, z) = (m.x as f64, m.z as f64);
            let tan2 = (x * x) / (z * z);
            let cos4 = (z * z / (x * x + z * z)).powi(2);
            let want = 1.0 / (PI64 * a2 * cos4 * (1.0 + tan2 / a2).powi(2));
            let got = ggx_d(m, alpha) as f64;
            assert!(got.is_finite(), "alpha {alpha}, theta {theta}: {got}");
            assert!(
                (got - want).abs() <= 1e-4 * want,
                "alpha {alpha}, theta {theta}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn visible_normals_integrate_to_one() {
    // integral G1(v, m) max(0, v.m) D(m) dm = cos(v): the projected area of the micro
    // surface seen from v equals that of the macro surface (Heitz 2014, eq. 2). It holds
    // only for the exact Smith G1 of GGX, so it checks G1 against D.
    for alpha in [0.1f32, 0.5, 1.0] {
        for theta in [0.0f32, 45.0, 80.0] {
            let v = dir(theta, 30.0);
            let s = integrate(0.0, PI64 / 2.0, 8000, 256, |m| {
                (smith_g1(v, m, alpha) * v.dot(m).max(0.0) * ggx_d(m, alpha)) as f64
            });
            assert!((s - v.z as f64).abs() < 3e-3 * v.z as f64 + 1e-4, "{alpha} {theta}: {s}");
        }
    }
}

#[test]
fn smith_g1_closed_form() {
    // At 60 degrees, tan^2 = 3: G1 = 2 / (1 + sqrt(1 + 3 alpha^2)).
    let v = dir(60.0, 0.0);
    let g = smith_g1(v, Vec3::Z, 0.5);
    assert!((g - 2.0 / (1.0 + 1.75f32.sqrt())).abs() < 1e-5, "{g}");
    assert_eq!(smith_g1(Vec3::Z, Vec3::Z, 0.3), 1.0);
    // A facet seen from its back masks completely.
    assert_eq!(smith_g1(dir(80.0, 0.0), dir(30.0, 180.0), 0.5), 0.0);
}

// --- chi-square test, after Mitsuba 3's `mitsuba.chi2` -------------------------------

/// ln Gamma(x), Lanczos (g = 7, n = 9).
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
    0.5 * (2.0 * PI64).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised upper incomplete gamma Q(a, x) (Numerical Recipes' gammq).
fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let (mut ap, mut sum) = (a, 1.0 / a);
        let mut del = sum;
        for _ in 0..10000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / 1e-300;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < 1e-300 {
                d = 1e-300;
            }
            c = b + an / c;
            if c.abs() < 1e-300 {
                c = 1e-300;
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

#[test]
fn chi2_survival_function_matches_tables() {
    // Tabulated critical values: P(chi2_1 > 6.635) = 0.01, P(chi2_10 > 18.307) = 0.05,
    // P(chi2_100 > 124.342) = 0.05.
    assert!((gamma_q(0.5, 6.635 / 2.0) - 0.01).abs() < 1e-4);
    assert!((gamma_q(5.0, 18.307 / 2.0) - 0.05).abs() < 1e-4);
    assert!((gamma_q(50.0, 124.342 / 2.0) - 0.05).abs() < 1e-4);
}

const NZ: usize = 40;
const NPHI: usize = 80;

/// The bin of a direction on the sphere: equal-area bins in (z, phi).
fn bin(w: Vec3) -> usize {
    let z = ((w.z + 1.0) * 0.5 * NZ as f32).clamp(0.0, NZ as f32 - 1.0) as usize;
    let phi = w.y.atan2(w.x).rem_euclid(2.0 * PI);
    let p = (phi / (2.0 * PI) * NPHI as f32).clamp(0.0, NPHI as f32 - 1.0) as usize;
    z * NPHI + p
}

/// Pearson's chi-square of `samples` draws of `sample` against `pdf` integrated over each
/// bin (midpoint rule on a sub-grid), low-expectation bins pooled into one; the p-value.
fn chi2_p_value(
    samples: usize,
    mut sample: impl FnMut(&mut Rng) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f32,
) -> f64 {
    let mut observed = vec![0.0f64; NZ * NPHI];
    let mut rng = Rng(0x9e37_79b9);
    for _ in 0..samples {
        if let Some(w) = sample(&mut rng) {
            assert!(w.is_finite() && (w.length() - 1.0).abs() < 1e-3, "{w}");
            observed[bin(w)] += 1.0;
        }
    }
    // The sub-grid is finer in z: lobes near the poles change fastest there.
    const SUB: usize = 12;
    const SUB_Z: usize = 64;
    let mut expected = vec![0.0f64; NZ * NPHI];
    let (dz, dp) = (2.0 / (NZ * SUB_Z) as f64, 2.0 * PI64 / (NPHI * SUB) as f64);
    for iz in 0..NZ * SUB_Z {
        let z = -1.0 + (iz as f64 + 0.5) * dz;
        let r = (1.0 - z * z).sqrt();
        for ip in 0..NPHI * SUB {
            let phi = (ip as f64 + 0.5) * dp;
            let w = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            expected[(iz / SUB_Z) * NPHI + ip / SUB] += pdf(w) as f64 * dz * dp * samples as f64;
        }
    }
    let (mut chi2, mut dof) = (0.0, 0usize);
    let (mut pooled_o, mut pooled_e) = (0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        if *e < 5.0 {
            pooled_o += o;
            pooled_e += e;
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1;
        }
    }
    if pooled_e >= 5.0 {
        chi2 += (pooled_o - pooled_e) * (pooled_o - pooled_e) / pooled_e;
        dof += 1;
    } else {
        // Too little expectation to test on its own: then there may be few samples there.
        assert!(pooled_o < 5.0 + 5.0 * pooled_e.sqrt().max(1.0), "{pooled_o} vs {pooled_e}");
    }
    gamma_q((dof - 1) as f64 / 2.0, chi2 / 2.0)
}

#[test]
fn metal_sampling_matches_its_pdf() {
    for roughness in [0.45f32, 0.7, 1.0] {
        for theta in [0.0f32, 40.0, 75.0] {
            let lobe = MetalLobe::new(roughness);
            let wo = dir(theta, 20.0);
            let p = chi2_p_value(
                400_000,
                |r| lobe.sample(wo, Vec2::new(r.next(), r.next())).map(|s| s.wi),
                |wi| lobe.pdf(wo, wi),
            );
            assert!(p >= 0.01, "roughness {roughness}, theta {theta}: p = {p}");
        }
    }
}

#[test]
fn rough_dielectric_sampling_matches_its_pdf() {
    for (roughness, ior) in [(0.45f32, 1.5f32), (0.7, 1.5), (0.6, 1.33)] {
        for theta in [10.0f32, 50.0, 75.0, 140.0, 170.0] {
            let lobe = RoughDielectricLobe::new(ior, roughness);
            let wo = dir(theta, 20.0);
            let p = chi2_p_value(
                400_000,
                |r| lobe.sample(wo, Vec2::new(r.next(), r.next()), r.next()).map(|s| s.wi),
                |wi| lobe.pdf(wo, wi),
            );
            assert!(p >= 0.01, "roughness {roughness}, ior {ior}, theta {theta}: p = {p}");
        }
    }
}

/// A wrong pdf must fail the same test: the test can tell.
#[test]
fn chi2_rejects_a_mismatched_pdf() {
    let lobe = MetalLobe::new(0.7);
    let other = MetalLobe::new(0.75);
    let wo = dir(40.0, 0.0);
    let p = chi2_p_value(
        400_000,
        |r| lobe.sample(wo, Vec2::new(r.next(), r.next())).map(|s| s.wi),
        |wi| other.pdf(wo, wi),
    );
    assert!(p < 1e-6, "{p}");
}

// --- energy --------------------------------------------------------------------------

/// `integral f(wo, wi) |cos(wi)| dwi` over the sphere by quadrature in theta.
fn albedo(f: impl Fn(Vec3) -> f32, t0: f64, t1: f64) -> f64 {
    integrate(t0, t1, 6000, 360, |wi| f(wi) as f64 * wi.z.abs() as f64)
}

#[test]
fn metal_white_furnace() {
    for roughness in [0.3f32, 0.5, 0.8, 1.0] {
        for theta in [0.0f32, 30.0, 60.0, 80.0] {
            let lobe = MetalLobe::new(roughness);
            let wo = dir(theta, 0.0);
            let a = albedo(|wi| lobe.eval(wo, wi), 0.0, PI64 / 2.0);
            assert!(a <= 1.0 + 2e-3, "roughness {roughness}, theta {theta}: {a}");
            // Single scattering loses little energy when the surface is smooth.
            if roughness <= 0.3 && theta <= 60.0 {
                assert!(a > 0.97, "roughness {roughness}, theta {theta}: {a}");
            }
            // It loses noticeably more at alpha = 1 (the separable G is the lower bound).
            // At alpha = 1, D = 1 / pi and G1(w) = 2 cos / (1 + cos): the albedo at normal
            // incidence is integral_0^1 cos / (1 + cos) dcos = 1 - ln 2.
            if roughness == 1.0 && theta == 0.0 {
                assert!((a - (1.0 - std::f64::consts::LN_2)).abs() < 1e-3, "{a}");
            }
            // Two-sided: from below the same.
            let b = albedo(|wi| lobe.eval(-wo, -wi), 0.0, PI64 / 2.0);
            assert!((a - b).abs() < 1e-9);
        }
    }
}

#[test]
fn rough_dielectric_white_furnace() {
    for roughness in [0.3f32, 0.6, 1.0] {
        for theta in [0.0f32, 40.0, 70.0, 120.0, 170.0] {
            let lobe = RoughDielectricLobe::new(1.5, roughness);
            let wo = dir(theta, 0.0);
            let r = albedo(|wi| lobe.eval(wo, if wo.z > 0.0 { wi } else { -wi }), 0.0, PI64 / 2.0);
            let t = albedo(|wi| lobe.eval(wo, if wo.z > 0.0 { -wi } else { wi }), 0.0, PI64 / 2.0);
            assert!(r + t <= 1.0 + 3e-3, "roughness {roughness}, theta {theta}: {r} + {t}");
            if roughness <= 0.3 && (theta == 0.0 || theta == 40.0) {
                assert!(r + t > 0.97, "roughness {roughness}, theta {theta}: {r} + {t}");
                // Nearly smooth at normal incidence: R close to R0 = ((n - 1) / (n + 1))^2.
                if theta == 0.0 {
                    assert!((r - 0.04).abs() < 0.01, "{r}");
                }
            }
        }
    }
}

#[test]
fn reciprocity() {
    let mut rng = Rng(12345);
    let metal = MetalLobe::new(0.6);
    let glass = RoughDielectricLobe::new(1.5, 0.5);
    for _ in 0..2000 {
        let (wo, wi) = (rng.dir(), rng.dir());
        let (a, b) = (metal.eval(wo, wi), metal.eval(wi, wo));
        assert!((a - b).abs() <= 1e-4 * a.max(b) + 1e-6, "{a} {b}");
        // Walter eq. 21 obeys f(wo, wi) / n(wi)^2 = f(wi, wo) / n(wo)^2.
        let n = |w: Vec3| if w.z > 0.0 { 1.0 } else { 1.5f32 };
        let (a, b) = (glass.eval(wo, wi) / n(wi).powi(2), glass.eval(wi, wo) / n(wo).powi(2));
        assert!((a - b).abs() <= 1e-3 * a.max(b) + 1e-6, "{wo} {wi}: {a} {b}");
    }
}

#[test]
fn sampling_weight_is_g1_of_the_light_direction() {
    // f |cos| / pdf = G1(wi, m) <= 1 for both lobes (no fireflies from the sampling).
    let mut rng = Rng(777);
    let metal = MetalLobe::new(0.5);
    let glass = RoughDielectricLobe::new(1.5, 0.5);
    for _ in 0..5000 {
        let wo = rng.dir();
        let u = Vec2::new(rng.next(), rng.next());
        if let Some(s) = metal.sample(wo, u) {
            assert!(s.weight <= 1.0 + 1e-3 && s.weight > 0.0, "{s:?}");
        }
        if let Some(s) = glass.sample(wo, u, rng.next()) {
            assert!(s.weight <= 1.0 + 1e-3 && s.weight > 0.0, "{s:?}");
        }
    }
}

#[test]
fn roughness_zero_is_the_smooth_limit() {
    let wo = dir(50.0, 30.0);
    let metal = MetalLobe::new(0.0);
    assert!(metal.is_delta());
    let s = metal.sample(wo, Vec2::new(0.3, 0.7)).unwrap();
    assert!((s.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
    assert_eq!((s.weight, metal.eval(wo, s.wi), metal.pdf(wo, s.wi)), (1.0, 0.0, 0.0));

    let glass = RoughDielectricLobe::new(1.5, 0.0);
    let f = fresnel_dielectric(wo.z, 1.5);
    let r = glass.sample(wo, Vec2::ZERO, f * 0.5).unwrap();
    assert!((r.wi - Vec3::new(-wo.x, -wo.y, wo.z)).length() < 1e-6);
    let t = glass.sample(wo, Vec2::ZERO, 0.5 * (1.0 + f)).unwrap();
    // Snell: sin(t) = sin(50 deg) / 1.5, on the far side.
    let sin_t = (t.wi.x * t.wi.x + t.wi.y * t.wi.y).sqrt();
    assert!((sin_t - 50f32.to_radians().sin() / 1.5).abs() < 1e-5 && t.wi.z < 0.0);
}

#[test]
fn total_internal_reflection_reflects_everything() {
    // From inside beyond the critical angle (41.8 deg) a nearly smooth surface reflects:
    // R + T = R stays close to 1.
    let lobe = RoughDielectricLobe::new(1.5, 0.2);
    let wo = dir(180.0 - 60.0, 0.0);
    let r = albedo(|wi| lobe.eval(wo, -wi), 0.0, PI64 / 2.0);
    let t = albedo(|wi| lobe.eval(wo, wi), 0.0, PI64 / 2.0);
    assert!(t < 0.01 && r > 0.97, "{r} {t}");
}
