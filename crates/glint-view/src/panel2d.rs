//! The 2D view's state: what it shows (the slice at the camera's height, the middle
//! row's ray trees, a picked pixel's tree), where it looks (zoom and pan), and its
//! drawing, redone only when something it shows changed.

use crate::rays::{self, PixelTree};
use crate::scene2d::{self, DisplayList};
use crate::slice;
use crate::view2d::View;
use glam::Vec2;
use glint::camera::Camera;
use glint::desc::RenderDesc;
use glint::scene::Scene;
use tiny_skia::Pixmap;

/// The right half of the window.
pub struct Panel2d {
    /// Side in pixels.
    size: u32,
    /// Draw the trees of every `every`-th pixel of the middle row.
    every: u32,
    view: View,
    trees: Vec<PixelTree>,
    picked: Option<PixelTree>,
    /// It must be laid out and drawn again.
    dirty: bool,
    pixmap: Pixmap,
    list: DisplayList,
}

impl Panel2d {
    /// A `size` x `size` view fitted to `scene` around `eye`.
    pub fn new(scene: &Scene, eye: glint::math::Vec3, size: u32) -> Option<Panel2d> {
        let (min, max) = slice::bounds(scene, eye);
        Some(Panel2d {
            size,
            every: 10,
            view: View::fit(min, max, size as f32),
            trees: Vec::new(),
            picked: None,
            dirty: true,
            pixmap: Pixmap::new(size, size)?,
            list: DisplayList::default(),
        })
    }

    /// Marks it for a redraw (the camera or the scene changed).
    pub fn invalidate(&mut self) {
        self.dirty = true;
    }

    /// Whether the next [`Panel2d::redraw`] has work to do.
    pub fn dirty(&self) -> bool {
        self.dirty
    }

    /// Every how many pixels of the middle row a tree is drawn.
    pub fn every(&self) -> u32 {
        self.every
    }

    /// More trees (`more`) or fewer, between every pixel and one per view.
    pub fn change_density(&mut self, more: bool) {
        self.every = if more { self.every.saturating_sub(1).max(1) } else { self.every + 1 };
        self.every = self.every.min(self.size);
        self.dirty = true;
    }

    /// Zooms by `1.15^lines` about `at` (panel pixels).
    pub fn zoom(&mut self, at: Vec2, lines: f32) {
        self.view.zoom_at(at, 1.15f32.powf(lines.clamp(-20.0, 20.0)));
        self.dirty = true;
    }

    /// Moves the view by a drag of `delta` pixels.
    pub fn pan(&mut self, delta: Vec2) {
        self.view.pan(delta);
        self.dirty = true;
    }

    /// Fits the view to `scene` around `eye`.
    pub fn fit(&mut self, scene: &Scene, eye: glint::math::Vec3) {
        let (min, max) = slice::bounds(scene, eye);
        self.view = View::fit(min, max, self.size as f32);
        self.dirty = true;
    }

    /// The inspected pixel's tree.
    pub fn picked(&self) -> Option<&PixelTree> {
        self.picked.as_ref()
    }

    /// Shows `tree` as the inspected one (`None` clears it).
    pub fn set_picked(&mut self, tree: Option<PixelTree>) {
        self.picked = tree;
        self.dirty = true;
    }

    /// The labels the display list places (text the overlay draws), in panel pixels.
    pub fn labels(&self) -> &[(Vec2, String)] {
        &self.list.labels
    }

    /// Lays out and draws it again if it is dirty: the slice at the camera's height, the
    /// middle row's trees (traced with `settings`) and the display list. Returns whether
    /// it did.
    pub fn redraw(&mut self, scene: &Scene, camera: &Camera, settings: &RenderDesc) -> bool {
        if !self.dirty {
            return false;
        }
        let cut = slice::slice(scene, camera.position.y);
        self.trees = rays::middle_row(scene, camera, settings, self.every);
        self.list =
            scene2d::build(scene, camera, &cut, &self.view, &self.trees, self.picked.as_ref());
        scene2d::rasterise(&self.list, &mut self.pixmap, self.picked.is_some());
        self.dirty = false;
        true
    }

    /// Copies its pixels into `frame` (rows of `stride`) at column `x0`.
    pub fn blit(&self, frame: &mut [u32], stride: usize, x0: usize) {
        scene2d::blit(&self.pixmap, frame, stride, x0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glint::desc::parse_str;

    #[test]
    fn redraws_only_when_dirty_and_density_stays_in_range() {
        let desc = parse_str(glint::DEFAULT_SCENE, "default.toml".as_ref()).unwrap();
        let scene = Scene::build(&desc).unwrap();
        let camera = Camera::new(&desc.camera, 64, 64);
        let mut p = Panel2d::new(&scene, camera.position, 64).unwrap();
        assert!(p.redraw(&scene, &camera, &desc.render));
        // 64 columns, every 10th: columns 0, 10, ..., 60.
        assert_eq!(p.trees.len(), 7);
        assert!(!p.redraw(&scene, &camera, &desc.render), "nothing changed");
        for _ in 0..20 {
            p.change_density(true);
        }
        assert_eq!(p.every(), 1);
        assert!(p.redraw(&scene, &camera, &desc.render));
        assert_eq!(p.trees.len(), 64);
        for _ in 0..100 {
            p.change_density(false);
        }
        assert_eq!(p.every(), 64, "at most one tree per view");
        let settings = RenderDesc { seed: 0, ..desc.render.clone() };
        let tree = rays::pick(&scene, &camera, &settings, 32, 32);
        p.set_picked(Some(tree.clone()));
        assert!(p.dirty());
        assert_eq!(p.picked(), Some(&tree));
        // The picked pixel's rays are drawn: pixels differ from the unpicked view.
        p.redraw(&scene, &camera, &desc.render);
        let with: Vec<u8> = p.pixmap.data().to_vec();
        p.set_picked(None);
        p.redraw(&scene, &camera, &desc.render);
        assert_ne!(with, p.pixmap.data());
    }
}
