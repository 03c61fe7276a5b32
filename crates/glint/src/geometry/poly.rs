//! Real roots of polynomials up to degree 4 in an interval, for the torus.
//!
//! Closed-form quartic solvers (Ferrari, Descartes) go through a resolvent cubic whose
//! rounding error is amplified near double roots, which is exactly where grazing rays
//! live. This solver instead isolates roots: between two consecutive roots of the
//! derivative a polynomial is monotone, so each such interval holds at most one root, and
//! it is bracketed by a sign change. The derivative's roots come from the same routine one
//! degree down, ending at a stable quadratic formula. Each bracketed root is then found by
//! Newton's method, safeguarded by bisection, in f64. No root is lost to cancellation and
//! none is invented: a root is reported only where the polynomial changes sign (or is
//! exactly zero).

/// Up to four real roots, ascending.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Roots {
    pub r: [f64; 4],
    pub n: usize,
}

impl Roots {
    pub fn as_slice(&self) -> &[f64] {
        &self.r[..self.n]
    }

    fn push(&mut self, x: f64) {
        // Exact zeros at interval ends may be seen twice; a polynomial of degree <= 4 has at
        // most four roots, so a full set is never grown.
        if self.n < 4 && (self.n == 0 || self.r[self.n - 1] < x) {
            self.r[self.n] = x;
            self.n += 1;
        }
    }
}

/// `sum c[i] x^i` and its derivative, by Horner's rule.
#[inline]
fn eval(c: &[f64], x: f64) -> (f64, f64) {
    let mut f = 0.0;
    let mut df = 0.0;
    for &ci in c.iter().rev() {
        df = df * x + f;
        f = f * x + ci;
    }
    (f, df)
}

/// The real roots of `sum c[i] x^i` (at most degree 4: `c.len() <= 5`) in `[lo, hi]`,
/// ascending. Non-finite coefficients or bounds give no roots.
pub(crate) fn roots_in(c: &[f64], lo: f64, hi: f64) -> Roots {
    let mut out = Roots::default();
    // `lo <= hi` is false for NaN bounds too.
    let ordered = lo <= hi;
    if c.is_empty() || !ordered || c.iter().any(|x| !x.is_finite()) {
        return out;
    }
    // Drop vanishing leading coefficients: the degree is what is left.
    let mut deg = c.len().saturating_sub(1).min(4);
    while deg > 0 && c[deg] == 0.0 {
        deg -= 1;
    }
    let c = &c[..=deg];
    match deg {
        0 => {}
        1 => {
            let x = -c[0] / c[1];
            if (lo..=hi).contains(&x) {
                out.push(x);
            }
        }
        2 => {
            let (a, b, k) = (c[2], c[1], c[0]);
            let disc = b * b - 4.0 * a * k;
            if disc >= 0.0 {
                // The root of larger magnitude first, the other by Vieta: no cancellation.
                let q = -0.5 * (b + disc.sqrt().copysign(b));
                let (x0, x1) = if q == 0.0 { (0.0, 0.0) } else { (q / a, k / q) };
                let (x0, x1) = if x0 <= x1 { (x0, x1) } else { (x1, x0) };
                for x in [x0, x1] {
                    if (lo..=hi).contains(&x) {
                        out.push(x);
                    }
                }
            }
        }
        _ => {
            let mut dc = [0.0f64; 4];
            for i in 1..=deg {
                dc[i - 1] = i as f64 * c[i];
            }
            let crit = roots_in(&dc[..deg], lo, hi);
            let mut a = lo;
            let (mut fa, _) = eval(c, a);
            if fa == 0.0 {
                out.push(a);
            }
            for &b in crit.as_slice().iter().chain(std::iter::once(&hi)) {
                let (fb, _) = eval(c, b);
                if fb == 0.0 {
                    out.push(b);
                } else if fa != 0.0 && (fa < 0.0) != (fb < 0.0) {
                    out.push(refine(c, a, b, fa));
                }
                a = b;
                fa = fb;
            }
        }
    }
    out
}

/// The root in `(a, b)` of a polynomial monotone there, with `f(a)` of sign `fa` and
/// `f(b)` of the other sign.
fn refine(c: &[f64], mut a: f64, mut b: f64, fa: f64) -> f64 {
    let mut x = 0.5 * (a + b);
    // Bisection alone needs at most ~64 halvings to exhaust f64; Newton usually takes 5.
    for _ in 0..100 {
        let (f, df) = eval(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == (fa < 0.0) {
            a = x;
        } else {
            b = x;
        }
        let newton = x - f / df;
        let next = if newton > a && newton < b { newton } else { 0.5 * (a + b) };
        if (next - x).abs() <= 1e-15 * x.abs().max(b - a).max(f64::MIN_POSITIVE)
            || next <= a
            || next >= b
        {
            return next.clamp(a, b);
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coefficients, lowest first, of the product of `(x - r)` over `roots`.
    fn from_roots(roots: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (i, &ci) in c.iter().enumerate() {
                next[i + 1] += ci;
                next[i] -= r * ci;
            }
            c = next;
        }
        c
    }

    #[test]
    fn four_distinct_roots() {
        let c = from_roots(&[-2.0, 0.5, 1.0, 3.0]);
        let r = roots_in(&c, -10.0, 10.0);
        assert_eq!(r.n, 4);
        for (got, want) in r.as_slice().iter().zip([-2.0, 0.5, 1.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Only those in the interval.
        assert_eq!(roots_in(&c, 0.0, 2.0).as_slice().len(), 2);
    }

    #[test]
    fn close_roots_are_kept_apart() {
        let c = from_roots(&[1.0, 1.0 + 1e-6, 5.0, 7.0]);
        let r = roots_in(&c, 0.0, 10.0);
        assert_eq!(r.n, 4);
        assert!((r.r[0] - 1.0).abs() < 1e-9 && (r.r[1] - 1.000001).abs() < 1e-9);
    }

    #[test]
    fn no_real_roots_and_lower_degrees() {
        // (x^2 + 1)(x^2 + 4)
        assert_eq!(roots_in(&[4.0, 0.0, 5.0, 0.0, 1.0], -100.0, 100.0).n, 0);
        assert_eq!(roots_in(&[-6.0, 1.0, 0.0, 0.0, 0.0], -100.0, 100.0).as_slice(), &[6.0]);
        let r = roots_in(&[2.0, -3.0, 1.0], -100.0, 100.0);
        assert_eq!(r.as_slice(), &[1.0, 2.0]);
        assert_eq!(roots_in(&[f64::NAN, 1.0], -1.0, 1.0).n, 0);
        assert_eq!(roots_in(&[0.0; 5], -1.0, 1.0).n, 0);
    }
}
