//! Acceleration structures: what makes the closest-hit and any-hit queries fast.

mod aggregate;
mod build;
mod bvh;
mod collapse;
pub mod query;
mod rays4;
mod slab;
mod sphere_packets;
mod ties;
mod wide;

pub use aggregate::{Aggregate, LEAF_ITEMS};

pub use build::{BINS, BuildQuality, SPATIAL_BUDGET, triangle_bounds};
pub use bvh::{Bvh, Node};
pub use query::{Leaving, PrimHit};
pub(crate) use ties::tie_bound;
pub use wide::{
    AllHits, HitFilter, Isa, MAX_PACKET_RAYS, Observer, PACKET, TraversalStats, TriPacket, WideBvh,
    WideNode,
};
