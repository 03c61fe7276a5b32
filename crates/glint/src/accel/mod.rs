//! Acceleration structures: what makes the closest-hit and any-hit queries fast.

mod build;
mod bvh;
mod sphere_packets;
mod wide;

pub use build::{BINS, BuildQuality, SPATIAL_BUDGET, triangle_bounds};
pub use bvh::{Bvh, Node};
pub use sphere_packets::SpherePackets;
pub use wide::{
    AllHits, HitFilter, Isa, MAX_PACKET_RAYS, Observer, PACKET, TraversalStats, TriPacket, WideBvh,
    WideNode,
};
