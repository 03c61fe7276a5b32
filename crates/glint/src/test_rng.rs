//! The unit tests' own random numbers: xorshift32, reproducible, no dependency.

use crate::math::Vec3;

/// xorshift32 in [0, 1): the tests' own random numbers.
pub(crate) struct Rng(pub u32);

impl Rng {
    pub fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        (self.0 >> 8) as f32 / (1u32 << 24) as f32
    }
    pub fn vec(&mut self, scale: f32) -> Vec3 {
        Vec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * scale
    }
    pub fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec(2.0);
            if v.length_squared() > 1e-4 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }
}
