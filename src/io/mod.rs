//! Import and export: mesh files (OBJ, PLY, STL) from bytes, the project file, the report, the frontier
//! file, and the exports (panels OBJ, schedule CSV, GLB).

pub mod error;
pub mod export;
pub mod frontier;
pub mod mesh_file;
pub mod obj;
pub mod ply;
pub mod project;
pub mod report;
pub mod report_build;
pub mod stl;
