//! Direct light at a surface, shared by both integrators: what one light would add, and
//! the shadow ray that decides whether it does.

use super::surface::Surface;
use crate::accel::MAX_PACKET_RAYS;
use crate::light::{Light, LightSample};
use crate::material::Bsdf;
use crate::math::{Ray, Rgb, Vec3};
use crate::scene::{Leaving, Scene};
use glam::Vec2;

/// A light's contribution if nothing blocks `shadow` before `t_max`.
pub(crate) struct Candidate {
    pub shadow: Ray,
    pub from: Leaving,
    pub t_max: f32,
    /// `E * cos` for a delta light, `L * cos / pdf` for a sampled one: the BSDF is left
    /// out so that it is evaluated only for unblocked lights.
    pub incident: Rgb,
    pub sample: LightSample,
}

impl Candidate {
    /// What the light adds through `bsdf` once its shadow ray is known to be unblocked.
    #[inline]
    pub fn contribution(&self, bsdf: &Bsdf, s: &Surface) -> Rgb {
        self.gain().contribution(bsdf, s)
    }

    /// The two values its contribution is made of, for a caller that keeps them apart
    /// from the shadow ray (Whitted's packets).
    #[inline]
    pub fn gain(&self) -> Gain {
        Gain { wi: self.sample.wi, incident: self.incident }
    }
}

/// What a light brings to a surface if its shadow ray is unblocked: the direction to it
/// and [`Candidate::incident`].
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Gain {
    wi: Vec3,
    incident: Rgb,
}

impl Gain {
    /// What the light adds through `bsdf` at `s`.
    #[inline]
    pub fn contribution(&self, bsdf: &Bsdf, s: &Surface) -> Rgb {
        bsdf.eval(s.wo, self.wi) * self.incident
    }
}

/// One sample of `light` toward the surface `s`, from two uniform numbers (delta lights
/// ignore them); `None` where it cannot light the side the shading normal is on (either
/// side for a BSDF that transmits).
#[inline]
pub(crate) fn light_candidate(
    scene: &Scene,
    light: &Light,
    s: &Surface,
    bsdf: &Bsdf,
    u: Vec2,
) -> Option<Candidate> {
    let ls = light.sample_li(s.it.surface.p, u)?;
    // A transmitting BSDF (rough glass) is lit from both sides of the surface.
    let cos = bsdf.n().dot(ls.wi);
    let cos = if bsdf.transmits() { cos.abs() } else { cos };
    // A delta light that sends nothing here (outside a spot's cone) costs no shadow ray.
    if cos <= 0.0 || (ls.is_delta() && ls.li == Rgb::ZERO) {
        return None;
    }
    let (shadow, from) = s.spawn(scene, ls.wi);
    let t_max = match light {
        // Stop short of the emitter itself, by pbrt's relative shadow epsilon.
        Light::Area { .. } => ls.distance * (1.0 - 1e-4),
        // A point (or a direction): nothing beyond it can block it.
        Light::Point { .. } | Light::Spot { .. } | Light::Directional { .. } | Light::Sky(_) => {
            ls.distance
        }
    };
    Some(Candidate { shadow, from, t_max, incident: ls.incident(cos), sample: ls })
}

/// What Whitted's packets read of a [`Candidate`]: the shadow ray, its leaving rule, its
/// bound and what the light brings if it is unblocked.
pub(crate) type Shadow = (Ray, Leaving, f32, Gain);

/// One light's shadow rays from up to [`MAX_PACKET_RAYS`] surfaces, in the arrays a packet
/// query reads (the first `len` of each), with the surface each leaves and what it brings.
pub(crate) struct ShadowPacket {
    rays: [Ray; MAX_PACKET_RAYS],
    t_max: [f32; MAX_PACKET_RAYS],
    from: [Leaving; MAX_PACKET_RAYS],
    /// The index, among the surfaces given to [`light_candidates`], of ray `i`'s surface.
    surface: [u8; MAX_PACKET_RAYS],
    gain: [Gain; MAX_PACKET_RAYS],
    len: usize,
}

impl Default for ShadowPacket {
    fn default() -> Self {
        ShadowPacket {
            rays: [Ray::new(Vec3::ZERO, Vec3::Z); MAX_PACKET_RAYS],
            t_max: [0.0; MAX_PACKET_RAYS],
            from: [Leaving::NOTHING; MAX_PACKET_RAYS],
            surface: [0; MAX_PACKET_RAYS],
            gain: [Gain::default(); MAX_PACKET_RAYS],
            len: 0,
        }
    }
}

impl ShadowPacket {
    /// The number of shadow rays.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether each shadow ray is blocked, traced as one packet query (none for none).
    #[inline]
    pub fn occluded(&self, scene: &Scene) -> [bool; MAX_PACKET_RAYS] {
        let (m, mut blocked) = (self.len, [false; MAX_PACKET_RAYS]);
        if m > 0 {
            scene.occluded_packet(
                &self.rays[..m],
                &self.t_max[..m],
                &self.from[..m],
                &mut blocked[..m],
            );
        }
        blocked
    }

    /// Adds to `sums[j]` what each ray whose `blocked` is false brings to its surface
    /// `j` of `lit` and `bsdfs`.
    pub fn add_unblocked(
        &self,
        blocked: &[bool],
        lit: &[Surface],
        bsdfs: &[Bsdf],
        sums: &mut [Rgb],
    ) {
        for (i, &blocked) in blocked[..self.len].iter().enumerate() {
            let j = self.surface[i] as usize;
            if !blocked {
                sums[j] += self.gain[i].contribution(&bsdfs[j], &lit[j]);
            }
        }
    }

    #[inline(always)]
    fn push(&mut self, surface: usize, (ray, from, t_max, gain): Shadow) {
        let m = self.len;
        (self.rays[m], self.from[m], self.t_max[m]) = (ray, from, t_max);
        (self.surface[m], self.gain[m]) = (surface as u8, gain);
        self.len = m + 1;
    }
}

/// [`light_candidate`] of `light` for each of `lit` (at most [`MAX_PACKET_RAYS`]), surface
/// `j` with the numbers `u(j)`, into `out` in the order of `lit`: the shadow rays of the
/// surfaces it can light. A point light's are made four surfaces at a time
/// ([`point_candidates4`]), the same bit for bit; other lights' one by one.
pub(crate) fn light_candidates(
    scene: &Scene,
    light: &Light,
    lit: &[Surface],
    bsdfs: &[Bsdf],
    mut u: impl FnMut(usize) -> Vec2,
    out: &mut ShadowPacket,
) {
    assert!(lit.len() <= MAX_PACKET_RAYS, "at most {MAX_PACKET_RAYS} surfaces");
    assert_eq!(lit.len(), bsdfs.len(), "a BSDF for each surface");
    out.len = 0;
    let Light::Point { position, intensity } = *light else {
        for (j, (s, bsdf)) in lit.iter().zip(bsdfs).enumerate() {
            if let Some(c) = light_candidate(scene, light, s, bsdf, u(j)) {
                out.push(j, (c.shadow, c.from, c.t_max, c.gain()));
            }
        }
        return;
    };
    let mut first = 0;
    while first < lit.len() {
        let n = (lit.len() - first).min(4);
        // The padding lanes repeat the group's last surface; their answers are not read.
        let four = std::array::from_fn(|i| {
            let j = first + i.min(n - 1);
            (&lit[j], &bsdfs[j])
        });
        let found = point_candidates4(position, intensity, four, n);
        for (i, shadow) in found.iter().enumerate() {
            if let Some(shadow) = shadow {
                out.push(first + i, *shadow);
            }
        }
        first += 4;
    }
}

/// [`light_candidate`] of a point light at `position` of intensity `intensity` for the
/// first `n` (1 to 4) of `lit`, one surface per SIMD lane (glam's `Vec4`: SSE on x86_64,
/// NEON on aarch64). Each operation is the scalar path's, in its order, lane for lane
/// (glam's `dot` adds `x` and `y` first, then `z`), so the candidates are the same bit for
/// bit; `light_candidate` stays the reference, and a test holds the two equal. A point
/// light's candidate is some 140 instructions one by one, and most of a Whitted camera
/// packet's direct light.
pub(crate) fn point_candidates4(
    position: Vec3,
    intensity: Rgb,
    lit: [(&Surface, &Bsdf); 4],
    n: usize,
) -> [Option<Shadow>; 4] {
    use glam::{BVec4A, Vec4};
    let (px, py, pz) = by_component(lit.map(|(s, _)| s.it.surface.p));
    // `Light::sample_li`: the direction and distance to the light, its irradiance.
    let (tx, ty, tz) =
        (Vec4::splat(position.x) - px, Vec4::splat(position.y) - py, Vec4::splat(position.z) - pz);
    let distance = ((tx * tx + ty * ty) + tz * tz).sqrt();
    let (wx, wy, wz) = (tx / distance, ty / distance, tz / distance);
    let d2 = distance * distance;
    let (ir, ig, ib) = (
        Vec4::splat(intensity.x) / d2,
        Vec4::splat(intensity.y) / d2,
        Vec4::splat(intensity.z) / d2,
    );
    let finite =
        |v: [Vec4; 3]| v[0].is_finite_mask() & v[1].is_finite_mask() & v[2].is_finite_mask();
    let arrives = finite([ir, ig, ib]) & finite([wx, wy, wz]);
    // The cosine at the shading normal, either side for a BSDF that transmits.
    let (nx, ny, nz) = by_component(lit.map(|(_, b)| b.n()));
    let cos = (nx * wx + ny * wy) + nz * wz;
    let transmits = BVec4A::from_array(lit.map(|(_, b)| b.transmits()));
    let cos = Vec4::select(transmits, cos.abs(), cos);
    let zero = Vec4::ZERO;
    let dark = ir.cmpeq(zero) & ig.cmpeq(zero) & ib.cmpeq(zero);
    let lights = arrives & !(cos.cmple(zero) | dark);
    // `Scene::spawn`: the origin off the surface by `offset_origin`, to the light's side.
    let (gx, gy, gz) = by_component(lit.map(|(s, _)| s.it.surface.ng));
    let (ex, ey, ez) = by_component(lit.map(|(s, _)| s.it.surface.p_err));
    let largest = px.abs().max(py.abs()).max(pz.abs());
    let d = ((gx.abs() * ex + gy.abs() * ey) + gz.abs() * ez) + largest * Vec4::splat(f32::EPSILON);
    let (ox, oy, oz) = (gx * d, gy * d, gz * d);
    let inward = ((wx * gx + wy * gy) + wz * gz).cmplt(zero);
    let (ox, oy, oz) = (
        Vec4::select(inward, px - ox, px + ox),
        Vec4::select(inward, py - oy, py + oy),
        Vec4::select(inward, pz - oz, pz + oz),
    );
    let (lights, inward) = (lights.bitmask(), inward.bitmask());
    let v = |a: Vec4, b: Vec4, c: Vec4, k: usize| {
        Vec3::new(a.to_array()[k], b.to_array()[k], c.to_array()[k])
    };
    std::array::from_fn(|k| {
        (k < n && lights & (1 << k) != 0).then(|| {
            let it = &lit[k].0.it;
            let wi = v(wx, wy, wz, k);
            let from = Leaving { prim: it.prim, inward: inward & (1 << k) != 0, part: it.hit.part };
            let incident = v(ir, ig, ib, k) * cos.to_array()[k];
            (Ray::new(v(ox, oy, oz, k), wi), from, distance.to_array()[k], Gain { wi, incident })
        })
    })
}

/// Four vectors as their `x`, `y` and `z` components, one vector per lane.
#[inline(always)]
fn by_component(v: [Vec3; 4]) -> (glam::Vec4, glam::Vec4, glam::Vec4) {
    let c = |i: usize| glam::Vec4::new(v[0][i], v[1][i], v[2][i], v[3][i]);
    (c(0), c(1), c(2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::Camera;
    use crate::desc::parse_file;
    use crate::texture::Cone;
    use std::path::Path;

    /// The surfaces of the default scene (diffuse, phong, a mirror and glass, seen from
    /// outside and from within the spheres) and of the primitives scene, with their BSDFs.
    fn surfaces() -> Vec<(Scene, Vec<(Surface, Bsdf)>)> {
        let mut out = Vec::new();
        for name in ["default", "primitives"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes").join(name);
            let desc = parse_file(&path.with_extension("toml")).unwrap();
            let scene = Scene::build(&desc).unwrap();
            let camera = Camera::new(&desc.camera, 48, 48);
            let mut rays = Vec::new();
            for y in 0..48 {
                for x in 0..48 {
                    rays.push(camera.ray(x as f32 + 0.5, y as f32 + 0.5, Vec2::ZERO));
                }
            }
            // From within each sphere's box, every way: hits from the inside.
            let mut state = 0x9e37_79b9u32;
            let mut next = || {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state >> 8) as f32 / (1u32 << 24) as f32 * 2.0 - 1.0
            };
            for b in scene.primitives.iter().filter_map(|p| p.shape.bounds()) {
                let c = (b.min + b.max) * 0.5;
                for _ in 0..64 {
                    let d = Vec3::new(next(), next(), next()).normalize_or(Vec3::X);
                    rays.push(Ray::new(c, d));
                }
            }
            let cone = Cone::camera(&camera);
            let mut lit = Vec::new();
            for ray in rays {
                let Some(hit) = scene.intersect(&ray, f32::INFINITY, Leaving::NOTHING) else {
                    continue;
                };
                let s = Surface::new(&scene, &ray, hit, cone);
                // Every kind of BSDF, delta ones and glass that transmits too.
                if let Some(bsdf) = s.bsdf(&scene) {
                    lit.push((s, bsdf));
                }
            }
            out.push((scene, lit));
        }
        out
    }

    #[test]
    fn point_lights_four_at_a_time_give_the_scalar_candidates_bit_for_bit() {
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        let all = surfaces();
        let kinds = all.iter().flat_map(|(_, lit)| lit);
        assert!(kinds.clone().any(|(_, b)| b.transmits()) && kinds.clone().any(|(s, _)| !s.front));
        for (scene, lit) in all {
            assert!(lit.len() > 1000, "{} surfaces", lit.len());
            // The scene's lights, lights all around, one on a surface (no direction), one
            // too far for its inverse square (no light), one dark.
            let mut lights: Vec<(Vec3, Rgb)> = scene
                .lights
                .iter()
                .filter_map(|l| match *l {
                    Light::Point { position, intensity } => Some((position, intensity)),
                    _ => None,
                })
                .collect();
            for i in 0..8 {
                let a = i as f32 * 0.8;
                lights.push((Vec3::new(6.0 * a.cos(), 4.0 - i as f32, 6.0 * a.sin()), Rgb::ONE));
            }
            lights.push((lit[7].0.it.surface.p, Rgb::splat(5.0)));
            lights.push((Vec3::new(3e19, 2e19, 1e19), Rgb::ONE));
            lights.push((Vec3::new(0.0, 5.0, 0.0), Rgb::ZERO));
            let (mut some, mut none) = (0, 0);
            for (position, intensity) in lights {
                let light = Light::Point { position, intensity };
                // Groups of 4, then of 3, 2 and 1 (the padding lanes repeat the last).
                for n in [4, 3, 2, 1] {
                    for group in lit.chunks(n) {
                        let four: [(&Surface, &Bsdf); 4] = std::array::from_fn(|i| {
                            let (s, b) = &group[i.min(group.len() - 1)];
                            (s, b)
                        });
                        let got = point_candidates4(position, intensity, four, group.len());
                        for (k, (s, bsdf)) in group.iter().enumerate() {
                            let want = light_candidate(&scene, &light, s, bsdf, Vec2::ZERO);
                            match (got[k], want) {
                                (None, None) => none += 1,
                                (Some((ray, from, t, gain)), Some(c)) => {
                                    some += 1;
                                    assert_eq!(
                                        (bits(ray.o), bits(ray.d)),
                                        (bits(c.shadow.o), bits(c.shadow.d))
                                    );
                                    assert_eq!((from, t.to_bits()), (c.from, c.t_max.to_bits()));
                                    assert_eq!(
                                        (bits(gain.wi), bits(gain.incident)),
                                        (bits(c.sample.wi), bits(c.incident))
                                    );
                                }
                                (got, want) => panic!(
                                    "lane {k} of {n}: {:?} against {:?}",
                                    got.is_some(),
                                    want.is_some()
                                ),
                            }
                            assert!(got[group.len()..].iter().all(Option::is_none));
                        }
                    }
                }
            }
            assert!(some > 10_000 && none > 10_000, "{some} lit, {none} unlit");
        }
    }

    #[test]
    fn a_packet_of_candidates_is_the_scalar_ones_in_order_with_their_surfaces() {
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        for (scene, lit) in surfaces() {
            let (surfaces, bsdfs): (Vec<Surface>, Vec<Bsdf>) = lit.into_iter().unzip();
            let mut lights = scene.lights.clone();
            lights.push(Light::Point { position: Vec3::new(-2.0, 3.0, 1.0), intensity: Rgb::ONE });
            lights.push(Light::Directional {
                direction: Vec3::new(0.3, -1.0, 0.2).normalize(),
                irradiance: Rgb::splat(2.0),
            });
            lights.push(Light::Spot {
                position: Vec3::new(1.0, 4.0, -1.0),
                direction: Vec3::NEG_Y,
                intensity: Rgb::ONE,
                cos_inner: 0.9,
                cos_outer: 0.7,
            });
            let (mut some, mut none) = (0, 0);
            let mut packet = ShadowPacket::default();
            for light in &lights {
                // Packets of every size from full to one, so groups of four end anywhere.
                for n in [MAX_PACKET_RAYS, 13, 6, 5, 1] {
                    for (c, (group, bsdfs)) in surfaces.chunks(n).zip(bsdfs.chunks(n)).enumerate() {
                        let u = |j: usize| Vec2::new((j as f32 + 0.5) / 16.0, (c % 7) as f32 / 7.0);
                        light_candidates(&scene, light, group, bsdfs, u, &mut packet);
                        let mut m = 0;
                        for (j, (s, bsdf)) in group.iter().zip(bsdfs).enumerate() {
                            let Some(want) = light_candidate(&scene, light, s, bsdf, u(j)) else {
                                none += 1;
                                continue;
                            };
                            some += 1;
                            assert!(m < packet.len, "surface {j} of {n} has no ray");
                            assert_eq!(packet.surface[m] as usize, j);
                            let ray = packet.rays[m];
                            assert_eq!(
                                (bits(ray.o), bits(ray.d)),
                                (bits(want.shadow.o), bits(want.shadow.d))
                            );
                            assert_eq!(
                                (packet.from[m], packet.t_max[m].to_bits()),
                                (want.from, want.t_max.to_bits())
                            );
                            let got = packet.gain[m].contribution(bsdf, s);
                            assert_eq!(bits(got), bits(want.contribution(bsdf, s)));
                            m += 1;
                        }
                        assert_eq!(packet.len, m, "packets of {n}");
                    }
                }
            }
            assert!(some > 10_000 && none > 1_000, "{some} lit, {none} unlit");
        }
    }

    #[test]
    fn unblocked_rays_add_to_their_own_surface_and_blocked_ones_nothing() {
        let bits = |v: Vec3| v.to_array().map(f32::to_bits);
        let (scene, lit) = surfaces().swap_remove(0);
        let (surfaces, bsdfs): (Vec<Surface>, Vec<Bsdf>) = lit.into_iter().take(12).unzip();
        let light = Light::Directional { direction: Vec3::NEG_Y, irradiance: Rgb::ONE };
        let mut packet = ShadowPacket::default();
        light_candidates(&scene, &light, &surfaces, &bsdfs, |_| Vec2::ZERO, &mut packet);
        assert!(packet.len >= 4, "{} rays", packet.len);
        let blocked: Vec<bool> = (0..packet.len).map(|i| i % 3 == 1).collect();
        let mut sums = [Rgb::splat(0.25); 12];
        packet.add_unblocked(&blocked, &surfaces, &bsdfs, &mut sums);
        let mut want = [Rgb::splat(0.25); 12];
        for i in (0..packet.len).filter(|i| i % 3 != 1) {
            let j = packet.surface[i] as usize;
            want[j] += bsdfs[j].eval(surfaces[j].wo, packet.gain[i].wi) * packet.gain[i].incident;
        }
        assert_eq!(sums.map(bits), want.map(bits));
        assert!(sums.iter().any(|c| *c != Rgb::splat(0.25)));
    }
}
