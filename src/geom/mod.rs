//! Geometry core: raw polygon meshes, the reference surface with its BVH, the layout (segments,
//! seams, adjacency), sampling of seams and segment interiors, rigid motions and frames.

pub mod polymesh;

pub use polymesh::PolyMesh;
