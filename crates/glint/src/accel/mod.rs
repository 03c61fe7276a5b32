//! Acceleration structures: what makes the closest-hit and any-hit queries fast.

mod sphere_packets;

pub use sphere_packets::SpherePackets;
