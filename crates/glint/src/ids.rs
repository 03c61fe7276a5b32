//! The ids of the scene's tables: [`PrimId`] names an entry of `Scene::primitives`,
//! [`MaterialId`] one of `Scene::materials`, [`TextureId`] one of `Scene::textures`. Each is a `u32` newtype, `repr(transparent)`
//! so a table of them is laid out as a table of `u32` (for GPU buffers), and distinct
//! types so a material index can no longer be passed where a primitive is meant.
//!
//! Indexing a table with its id goes through [`PrimId::index`] and friends; a table that
//! may be indexed with an id from elsewhere (a scene built in code) is read with `get`.

use std::fmt;

macro_rules! id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[repr(transparent)]
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);

        impl $name {
            /// The position in its table.
            #[inline(always)]
            pub const fn index(self) -> usize {
                self.0 as usize
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

id!(
    /// An entry of `Scene::primitives`: the `objects[i]` of the file in order, then the
    /// primitives of model files.
    PrimId
);
id!(
    /// An entry of `Scene::materials`.
    MaterialId
);

id!(
    /// An entry of `Scene::textures`: every colour a material reads (a constant colour
    /// included) and every normal map.
    TextureId
);

impl PrimId {
    /// No primitive: what a camera ray leaves ([`crate::scene::Leaving::NOTHING`]).
    pub const NONE: PrimId = PrimId(u32::MAX);
}
