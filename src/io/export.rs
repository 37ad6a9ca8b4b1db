//! Exports: panels OBJ (one object per panel, vertices on the panel), schedule CSV, and a
//! binary glTF (GLB) scene of the panels. Writers return bytes; the CLI writes them atomically.

use glam::DVec3;

use super::report::Report;

/// One panel's triangle mesh, world coordinates.
#[derive(Debug, Clone, Default)]
pub struct PanelMesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// Panels OBJ: `# mold <id> <type>` then `o panel_<id>` per panel.
pub fn panels_obj(report: &Report, meshes: &[PanelMesh]) -> String {
    use std::fmt::Write;
    let mut s = String::from("# paneling panels: one object per panel, world coordinates\n");
    let mut base = 1usize;
    for (p, m) in report.panels.iter().zip(meshes) {
        let _ = writeln!(s, "# mold {} {}", p.mold, p.kind);
        let _ = writeln!(s, "o panel_{}", p.id);
        for v in &m.positions {
            let _ = writeln!(s, "v {} {} {}", v.x, v.y, v.z);
        }
        for t in &m.triangles {
            let _ = writeln!(s, "f {} {} {}", t[0] as usize + base, t[1] as usize + base, t[2] as usize + base);
        }
        base += m.positions.len();
    }
    s
}

/// Schedule CSV, one row per panel.
pub fn schedule_csv(report: &Report, meshes: &[PanelMesh]) -> String {
    use std::fmt::Write;
    let mut s = String::from("panel_id,segment,mold_id,type,area_m2,max_divergence_mm,max_kink_deg,max_deviation_mm,centroid_x,centroid_y,centroid_z,cost\n");
    let reuse: Vec<usize> = report.molds.iter().map(|m| m.panel_count).collect();
    for (p, m) in report.panels.iter().zip(meshes) {
        let c = if m.positions.is_empty() { DVec3::ZERO } else { m.positions.iter().copied().sum::<DVec3>() / m.positions.len() as f64 };
        // A panel's cost: its own panel cost plus its share of its mold.
        let mold = report.cost_table.mold_cost.get(&p.kind).copied().unwrap_or(0.0);
        let cost = report.cost_table.panel_cost.get(&p.kind).copied().unwrap_or(0.0) + mold / reuse.get(p.mold).copied().unwrap_or(1).max(1) as f64;
        let _ = writeln!(
            s,
            "{},{},{},{},{:.6},{:.6},{:.6},{:.6},{},{},{},{:.6}",
            p.id, p.segment, p.mold, p.kind, p.area_m2, p.max_divergence_mm, p.max_kink_deg, p.max_deviation_mm, c.x, c.y, c.z, cost
        );
    }
    s
}

/// A GLB scene: one node/mesh per panel (f32 positions relative to `origin`, plus the node's
/// translation = origin, so large world coordinates keep their precision).
pub fn panels_glb(report: &Report, meshes: &[PanelMesh]) -> Vec<u8> {
    let origin = {
        let (mut n, mut s) = (0usize, DVec3::ZERO);
        for m in meshes {
            n += m.positions.len();
            s += m.positions.iter().copied().sum::<DVec3>();
        }
        if n > 0 { s / n as f64 } else { DVec3::ZERO }
    };
    let mut bin: Vec<u8> = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut gl_meshes = Vec::new();
    let mut nodes = Vec::new();
    for (i, m) in meshes.iter().enumerate() {
        let mut lo = [f32::INFINITY; 3];
        let mut hi = [f32::NEG_INFINITY; 3];
        let off = bin.len();
        for v in &m.positions {
            let r = (*v - origin).as_vec3().to_array();
            for k in 0..3 {
                lo[k] = lo[k].min(r[k]);
                hi[k] = hi[k].max(r[k]);
                bin.extend_from_slice(&r[k].to_le_bytes());
            }
        }
        views.push(format!(r#"{{"buffer":0,"byteOffset":{off},"byteLength":{},"target":34962}}"#, bin.len() - off));
        let ioff = bin.len();
        for t in &m.triangles {
            for &k in t {
                bin.extend_from_slice(&k.to_le_bytes());
            }
        }
        views.push(format!(r#"{{"buffer":0,"byteOffset":{ioff},"byteLength":{},"target":34963}}"#, bin.len() - ioff));
        let fmt = |a: [f32; 3]| if a[0].is_finite() { format!("[{},{},{}]", a[0], a[1], a[2]) } else { "[0,0,0]".into() };
        accessors.push(format!(r#"{{"bufferView":{},"componentType":5126,"count":{},"type":"VEC3","min":{},"max":{}}}"#, 2 * i, m.positions.len(), fmt(lo), fmt(hi)));
        accessors.push(format!(r#"{{"bufferView":{},"componentType":5125,"count":{},"type":"SCALAR"}}"#, 2 * i + 1, m.triangles.len() * 3));
        gl_meshes.push(format!(r#"{{"primitives":[{{"attributes":{{"POSITION":{}}},"indices":{}}}]}}"#, 2 * i, 2 * i + 1));
        let name = report.panels.get(i).map(|p| format!("panel_{}_{}_mold_{}", p.id, p.kind, p.mold)).unwrap_or_default();
        nodes.push(format!(r#"{{"mesh":{i},"name":"{name}","translation":[{},{},{}]}}"#, origin.x, origin.y, origin.z));
    }
    let scene_nodes: Vec<String> = (0..nodes.len()).map(|i| i.to_string()).collect();
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"paneling"}},"scene":0,"scenes":[{{"nodes":[{}]}}],"nodes":[{}],"meshes":[{}],"accessors":[{}],"bufferViews":[{}],"buffers":[{{"byteLength":{}}}]}}"#,
        scene_nodes.join(","), nodes.join(","), gl_meshes.join(","), accessors.join(","), views.join(","), bin.len()
    );
    let mut jb = json.into_bytes();
    while jb.len() % 4 != 0 {
        jb.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + jb.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(jb.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&jb);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}
