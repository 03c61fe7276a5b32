//! The camera: pinhole or thin lens, with the scene format's conventions. Pixel (0, 0) is
//! the top-left; the camera's right is `normalize(cross(forward, up))`; `fov` is vertical.

use crate::desc::{CameraDesc, SceneDesc};
use crate::math::{Ray, Vec3};
use crate::sampling::concentric_disk;
use glam::Vec2;

#[derive(Clone, Debug)]
pub struct Camera {
    pub position: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit, toward the right of the image.
    pub right: Vec3,
    /// Unit, toward the top of the image.
    pub up: Vec3,
    /// `tan(fov / 2)`: half the image height at distance 1.
    pub tan_half: f32,
    pub aspect: f32,
    pub aperture: f32,
    pub focus_distance: f32,
    pub width: u32,
    pub height: u32,
    /// `right * tan_half * aspect` and `up * tan_half`: the image plane's half extents at
    /// distance 1, so a direction costs two multiply-adds per axis.
    right_extent: Vec3,
    up_extent: Vec3,
    /// `2 / width`, `2 / height`.
    pixel_scale: Vec2,
    /// `atan(2 tan(fov / 2) / height)`, kept so a camera ray does not pay for an `atan`.
    spread: f32,
}

impl Camera {
    /// A camera for an image of `width` x `height`. The description is already validated
    /// (`look_at != position`, `up` not parallel to the view).
    pub fn new(desc: &CameraDesc, width: u32, height: u32) -> Camera {
        // The frame is built in f64, each vector normalised by its largest component
        // first: in f32 an `up` of [0, 1e-23, 0] squares to 0 and one of [0, 1e20, 0] to
        // infinity, and a `look_at` 2e19 away overflows its squared distance. The parser
        // refused only what no normalisation can save (zero, or parallel vectors).
        let to_target = desc.look_at.as_dvec3() - desc.position.as_dvec3();
        let unit = |v: glam::DVec3| crate::limits::normalize_f64(v).unwrap_or(glam::DVec3::Z);
        let forward64 = unit(to_target);
        let right64 = unit(forward64.cross(unit(desc.up.as_dvec3())));
        let (forward, right) = (forward64.as_vec3a(), right64.as_vec3a());
        let up = right64.cross(forward64).as_vec3a();
        let tan_half = (desc.fov.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        Camera {
            position: desc.position,
            forward,
            right,
            up,
            tan_half,
            aspect,
            aperture: desc.aperture,
            focus_distance: desc.focus_distance.unwrap_or(to_target.length() as f32),
            width,
            height,
            right_extent: right * (tan_half * aspect),
            up_extent: up * tan_half,
            pixel_scale: Vec2::new(2.0 / width as f32, 2.0 / height as f32),
            spread: (2.0 * tan_half / height as f32).atan(),
        }
    }

    /// The camera of a scene file: its `[camera]` at its `[render]` resolution.
    pub fn of(desc: &SceneDesc) -> Camera {
        Camera::new(&desc.camera, desc.render.width, desc.render.height)
    }

    /// The angle one pixel subtends at the image centre, `atan(2 tan(fov / 2) / height)`:
    /// the spread of a camera ray's cone (see [`crate::texture::Cone`]).
    pub fn pixel_spread(&self) -> f32 {
        self.spread
    }

    /// The unnormalised direction through image position `(px, py)` in pixels (pixel
    /// centres at `x + 0.5`), as `forward + right * sx + up * sy`.
    #[inline]
    pub fn direction(&self, px: f32, py: f32) -> Vec3 {
        let sx = px * self.pixel_scale.x - 1.0;
        let sy = 1.0 - py * self.pixel_scale.y;
        self.forward + self.right_extent * sx + self.up_extent * sy
    }

    /// The primary ray through image position `(px, py)`; `lens` in [0, 1)^2 picks the
    /// point on the lens and is ignored for a pinhole. Directions are unit length.
    #[inline]
    pub fn ray(&self, px: f32, py: f32, lens: Vec2) -> Ray {
        let d = self.direction(px, py);
        if self.aperture <= 0.0 {
            return Ray::new(self.position, d.normalize());
        }
        // `d` has unit length along `forward`, so the focus plane is at `d * focus`.
        let focus = self.position + d * self.focus_distance;
        let l = concentric_disk(lens) * self.aperture;
        let o = self.position + self.right * l.x + self.up * l.y;
        Ray::new(o, (focus - o).normalize())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn cam() -> Camera {
        Camera::new(&CameraDesc::default(), 200, 100)
    }

    #[test]
    fn default_camera_looks_down_minus_z_with_x_right_and_y_up() {
        let c = cam();
        assert_eq!(c.forward, Vec3::NEG_Z);
        assert_eq!(c.right, Vec3::X);
        assert_eq!(c.up, Vec3::Y);
        let centre = c.ray(100.0, 50.0, Vec2::ZERO);
        assert_relative_eq!(centre.d.z, -1.0);
    }

    #[test]
    fn fov_is_vertical_and_pixel_zero_is_top_left() {
        let c = cam();
        // Top edge of the image at fov 90 is 45 degrees up; left edge 2x as wide.
        let top = c.direction(100.0, 0.0);
        assert_relative_eq!(top.y, 1.0);
        let left = c.direction(0.0, 50.0);
        assert_relative_eq!(left.x, -2.0);
        let first = c.direction(0.5, 0.5);
        assert!(first.x < 0.0 && first.y > 0.0);
    }

    #[test]
    fn thin_lens_rays_meet_on_the_focus_plane() {
        let desc = CameraDesc { aperture: 0.5, focus_distance: Some(4.0), ..CameraDesc::default() };
        let c = Camera::new(&desc, 64, 64);
        let a = c.ray(10.0, 20.0, Vec2::new(0.1, 0.9));
        let b = c.ray(10.0, 20.0, Vec2::new(0.8, 0.3));
        let pa = a.at((-4.0 - a.o.z) / a.d.z);
        let pb = b.at((-4.0 - b.o.z) / b.d.z);
        assert!((pa - pb).length() < 1e-5);
        assert!((a.o - b.o).length() > 0.01);
    }
}
