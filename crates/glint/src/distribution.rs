//! Piecewise-constant distributions for importance sampling a tabulated function: in 1D,
//! and in 2D over [0, 1]^2 as a marginal over rows and a conditional in each row (pbrt-v4's
//! `PiecewiseConstant1D` and `PiecewiseConstant2D`). The sky light samples its image
//! through one.

use glam::Vec2;

/// A density proportional to `func` on `n` equal cells of [0, 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution1D {
    func: Vec<f32>,
    /// `cdf[i]` is the probability of the cells before `i`; `cdf[n] = 1`.
    cdf: Vec<f32>,
    /// The integral of `func` over [0, 1) (the mean of the cells).
    integral: f32,
}

impl Distribution1D {
    /// The distribution of the non-negative cell values `func` (negative and non-finite
    /// values count as 0). All zero (or empty) gives a uniform density with integral 0.
    pub fn new(func: &[f32]) -> Distribution1D {
        let n = func.len().max(1);
        let mut f: Vec<f32> =
            func.iter().map(|&v| if v.is_finite() && v > 0.0 { v } else { 0.0 }).collect();
        if f.is_empty() {
            f.push(0.0);
        }
        let mut cdf = Vec::with_capacity(n + 1);
        let mut sum = 0f64;
        cdf.push(0.0);
        for &v in &f {
            sum += f64::from(v) / n as f64;
            cdf.push(sum as f32);
        }
        let integral = sum as f32;
        if sum > 0.0 {
            for c in &mut cdf {
                *c = (f64::from(*c) / sum) as f32;
            }
        } else {
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n as f32;
            }
        }
        cdf[n] = 1.0;
        Distribution1D { func: f, cdf, integral }
    }

    pub fn len(&self) -> usize {
        self.func.len()
    }

    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// The integral of the function over [0, 1).
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// A point in [0, 1) for the uniform `u`, with its density and its cell.
    pub fn sample(&self, u: f32) -> (f32, f32, usize) {
        let n = self.func.len();
        // The last cell whose cdf is <= u (cdf[0] = 0 <= u always).
        let i = self.cdf.partition_point(|&c| c <= u).saturating_sub(1).min(n - 1);
        let width = self.cdf[i + 1] - self.cdf[i];
        let du = if width > 0.0 { ((u - self.cdf[i]) / width).clamp(0.0, 1.0) } else { 0.5 };
        let x = ((i as f32 + du) / n as f32).min(1.0 - f32::EPSILON * 0.5);
        (x, self.pdf_cell(i), i)
    }

    /// The density at `x` in [0, 1).
    pub fn pdf(&self, x: f32) -> f32 {
        let n = self.func.len();
        let i = ((x * n as f32) as usize).min(n - 1);
        self.pdf_cell(i)
    }

    fn pdf_cell(&self, i: usize) -> f32 {
        if self.integral > 0.0 { self.func[i] / self.integral } else { 1.0 }
    }
}

/// A density on [0, 1)^2 proportional to a `width x height` table (row `j` covers
/// `v` in `[j / height, (j + 1) / height)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Distribution2D {
    rows: Vec<Distribution1D>,
    marginal: Distribution1D,
}

impl Distribution2D {
    /// `func` holds `height` rows of `width` values.
    pub fn new(func: &[f32], width: usize, height: usize) -> Distribution2D {
        let (width, height) = (width.max(1), height.max(1));
        let rows: Vec<Distribution1D> = (0..height)
            .map(|j| Distribution1D::new(func.get(j * width..(j + 1) * width).unwrap_or(&[])))
            .collect();
        let marginal = Distribution1D::new(&rows.iter().map(|r| r.integral()).collect::<Vec<_>>());
        Distribution2D { rows, marginal }
    }

    /// The integral of the function over [0, 1)^2; 0 when it is zero everywhere.
    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// A point of [0, 1)^2 for uniform `u`, and its density.
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (v, pv, j) = self.marginal.sample(u.y);
        let (x, pu, _) = self.rows[j].sample(u.x);
        (Vec2::new(x, v), pu * pv)
    }

    /// The density at `p` in [0, 1)^2.
    pub fn pdf(&self, p: Vec2) -> f32 {
        let h = self.rows.len();
        let j = ((p.y * h as f32) as usize).min(h - 1);
        self.marginal.pdf_cell(j) * self.rows[j].pdf(p.x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    #[test]
    fn one_dimension_follows_its_cells() {
        let d = Distribution1D::new(&[1.0, 3.0, 0.0, 4.0]);
        assert!((d.integral() - 2.0).abs() < 1e-6);
        // Densities are value / integral.
        assert_eq!(d.pdf(0.1), 0.5);
        assert_eq!(d.pdf(0.3), 1.5);
        assert_eq!(d.pdf(0.6), 0.0);
        assert_eq!(d.pdf(0.9), 2.0);
        // The cdf: cell 1 starts at 1/8 of the mass, cell 3 at 4/8.
        let (x, pdf, i) = d.sample(0.125 + 0.375 * 0.5);
        assert_eq!(i, 1);
        assert!((x - 0.375).abs() < 1e-6 && pdf == 1.5);
        let (x, _, i) = d.sample(0.75);
        assert_eq!(i, 3);
        assert!((x - 0.875).abs() < 1e-6);
        // The empty cell is never chosen.
        assert!((0..1000).all(|k| d.sample(k as f32 / 1000.0).2 != 2));
    }

    #[test]
    fn all_zero_is_uniform_with_integral_zero() {
        let d = Distribution1D::new(&[0.0, 0.0, f32::NAN]);
        assert_eq!(d.integral(), 0.0);
        assert_eq!(d.pdf(0.5), 1.0);
        let (x, _, _) = d.sample(0.5);
        assert!((x - 0.5).abs() < 1e-6);
    }

    /// A table with a bright spot, a dark half and a zero row.
    fn table() -> (Vec<f32>, usize, usize) {
        let (w, h) = (16, 8);
        let mut f = vec![0f32; w * h];
        for j in 0..h {
            for i in 0..w {
                f[j * w + i] = if j == 2 {
                    0.0
                } else {
                    (i as f32 * 0.3).sin().abs() + if (i, j) == (11, 5) { 40.0 } else { 0.1 }
                };
            }
        }
        (f, w, h)
    }

    #[test]
    fn the_2d_pdf_integrates_to_one() {
        let (f, w, h) = table();
        let d = Distribution2D::new(&f, w, h);
        let n = 400;
        let mut sum = 0f64;
        for a in 0..n {
            for b in 0..n {
                let p = Vec2::new((a as f32 + 0.5) / n as f32, (b as f32 + 0.5) / n as f32);
                sum += d.pdf(p) as f64;
            }
        }
        sum /= (n * n) as f64;
        assert!((sum - 1.0).abs() < 1e-4, "{sum}");
        // And the pdf is the table over its mean, cell by cell.
        let mean = f.iter().sum::<f32>() / f.len() as f32;
        let at = |i: usize, j: usize| {
            d.pdf(Vec2::new((i as f32 + 0.5) / w as f32, (j as f32 + 0.5) / h as f32))
        };
        assert!((at(11, 5) - f[5 * w + 11] / mean).abs() < 1e-3 * at(11, 5));
        assert_eq!(at(4, 2), 0.0);
    }

    #[test]
    fn the_2d_sampling_histogram_matches_the_pdf() {
        let (f, w, h) = table();
        let d = Distribution2D::new(&f, w, h);
        let mut rng = Rng(12345);
        let samples = 400_000;
        let mut counts = vec![0f64; w * h];
        for _ in 0..samples {
            let (p, pdf) = d.sample(Vec2::new(rng.next(), rng.next()));
            assert!(p.x >= 0.0 && p.x < 1.0 && p.y >= 0.0 && p.y < 1.0);
            assert!((pdf - d.pdf(p)).abs() <= 1e-4 * pdf, "sampled pdf agrees with pdf");
            let (i, j) = ((p.x * w as f32) as usize, (p.y * h as f32) as usize);
            counts[j * w + i] += 1.0;
        }
        // Each cell's count against samples * pdf * cell area, within 5 standard deviations.
        for j in 0..h {
            for i in 0..w {
                let p = (i as f32 + 0.5) / w as f32;
                let q = (j as f32 + 0.5) / h as f32;
                let expected = samples as f64 * d.pdf(Vec2::new(p, q)) as f64 / (w * h) as f64;
                let got = counts[j * w + i];
                assert!(
                    (got - expected).abs() <= 5.0 * expected.sqrt() + 1.0,
                    "cell ({i}, {j}): {got} vs {expected}"
                );
            }
        }
    }
}
