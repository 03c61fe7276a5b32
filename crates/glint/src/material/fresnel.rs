use crate::math::Vec3;

/// The mirror image of `w` about `n` (both pointing away from the surface).
#[inline]
pub fn reflect(w: Vec3, n: Vec3) -> Vec3 {
    n * (2.0 * w.dot(n)) - w
}

/// The refracted direction for `wo` (unit, pointing away, on the side of `n`) and
/// `eta = n_transmitted / n_incident`; `None` on total internal reflection.
#[inline]
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(n);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wo / eta + n * (cos_i / eta - cos_t))
}

/// Unpolarised Fresnel reflectance of a dielectric interface, exact. `cos_i` is the cosine
/// on the incident side (>= 0), `eta = n_transmitted / n_incident`. 1 on total internal
/// reflection.
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (r_parl * r_parl + r_perp * r_perp)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn normal_incidence_is_r0() {
        let r0 = ((1.5f32 - 1.0) / (1.5 + 1.0)).powi(2);
        assert_relative_eq!(fresnel_dielectric(1.0, 1.5), r0, max_relative = 1e-6);
        assert_relative_eq!(fresnel_dielectric(1.0, 1.0 / 1.5), r0, max_relative = 1e-5);
    }

    #[test]
    fn brewster_angle_has_no_parallel_reflection() {
        // At Brewster's angle r_parl = 0, so F = r_perp^2 / 2, r_perp = cos(i+t)/... known:
        let theta_b = 1.5f32.atan();
        let cos_i = theta_b.cos();
        let cos_t = (1.0 - (theta_b.sin() / 1.5).powi(2)).sqrt();
        let r_perp = (cos_i - 1.5 * cos_t) / (cos_i + 1.5 * cos_t);
        assert_relative_eq!(
            fresnel_dielectric(cos_i, 1.5),
            0.5 * r_perp * r_perp,
            max_relative = 1e-4
        );
    }

    #[test]
    fn total_internal_reflection() {
        // Critical angle from glass: sin = 1/1.5.
        let crit = (1.0f32 / 1.5).asin();
        assert_eq!(fresnel_dielectric((crit + 0.01).cos(), 1.0 / 1.5), 1.0);
        assert!(fresnel_dielectric((crit - 0.01).cos(), 1.0 / 1.5) < 1.0);
        let wo = Vec3::new((crit + 0.01).sin(), 0.0, (crit + 0.01).cos());
        assert!(refract(wo, Vec3::Z, 1.0 / 1.5).is_none());
    }

    #[test]
    fn refraction_obeys_snell() {
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let t = refract(wo, Vec3::Z, 1.5).unwrap();
        assert_relative_eq!(t.length(), 1.0, max_relative = 1e-6);
        assert_relative_eq!(-t.x, 0.6 / 1.5, max_relative = 1e-6);
        assert!(t.z < 0.0);
        assert_eq!(reflect(wo, Vec3::Z), Vec3::new(-0.6, 0.0, 0.8));
    }
}
