//! Raw polygon meshes as importers produce them, before any validation beyond indices.

use glam::DVec3;

/// A polygon mesh as read from a file: vertices, polygon faces (0-based indices) and polylines
/// (OBJ `l` elements, used to mark sharp layout edges). Importers guarantee finite coordinates
/// and in-range indices; faces have at least three entries.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PolyMesh {
    pub vertices: Vec<DVec3>,
    pub faces: Vec<Vec<u32>>,
    pub lines: Vec<Vec<u32>>,
}

impl PolyMesh {
    /// Fan-triangulates every face (for surfaces given with polygons).
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let mut t = Vec::with_capacity(self.faces.len());
        for f in &self.faces {
            for k in 1..f.len().saturating_sub(1) {
                t.push([f[0], f[k], f[k + 1]]);
            }
        }
        t
    }
}
