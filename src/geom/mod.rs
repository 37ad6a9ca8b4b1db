//! Geometry core: raw polygon meshes, the reference surface with its BVH, the layout (segments,
//! seams, adjacency), sampling of seams and segment interiors, rigid motions and frames.

pub mod polymesh;
pub mod surface;
pub mod layout;
pub mod sampling;

pub use polymesh::PolyMesh;
pub use surface::{Hit, Surface};
pub use layout::{Edge, Layout, SharpSource};

use glam::DVec3;

/// Two unit tangents (t1, t2) of the unit normal `n`, with (t1, t2, n) right-handed; t1 is
/// perpendicular to x (to y where `n` is near x). A fixed choice, so results are reproducible.
pub fn tangents(n: DVec3) -> (DVec3, DVec3) {
    let t1 = if n.x.abs() < 0.9 { DVec3::X.cross(n) } else { DVec3::Y.cross(n) }.normalize();
    (t1, n.cross(t1))
}
