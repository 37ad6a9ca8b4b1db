//! Geometry core: raw polygon meshes, the reference surface with its BVH, the layout (segments,
//! seams, adjacency), sampling of seams and segment interiors, rigid motions and frames.

pub mod polymesh;
pub mod surface;
pub mod layout;
pub mod sampling;

pub use polymesh::PolyMesh;
pub use surface::{Hit, Surface};
pub use layout::{Edge, Layout, SharpSource};
