//! The page's downloads of a solution: panels OBJ and schedule CSV (SPEC section 6) and a
//! binary glTF (GLB) scene with one node per panel, coloured by mold type.

use std::fmt::Write;

use glam::DVec3;
use serde_json::json;
use wasm_bindgen::JsValue;

use super::worker::Solution;
use crate::io::project::Project;

/// `format` = `panels-obj` | `schedule-csv` (strings) | `glb` (a `Uint8Array`).
pub fn export(format: &str, project: &Project, sol: &Solution) -> Result<JsValue, String> {
    match format {
        "panels-obj" => Ok(JsValue::from_str(&panels_obj(sol))),
        "schedule-csv" => Ok(JsValue::from_str(&schedule_csv(sol))),
        "glb" => Ok(js_sys::Uint8Array::from(&glb(project, sol)[..]).into()),
        _ => Err(format!("unknown export format {format:?} (panels-obj, schedule-csv, glb, project-json)")),
    }
}

/// One `o panel_<id>` per panel, preceded by `# mold <id> <type>`; world coordinates.
pub fn panels_obj(sol: &Solution) -> String {
    let mut s = String::from("# paneling panels\n");
    let mut base = 1usize;
    for (panel, m) in sol.report.panels.iter().zip(&sol.panel_meshes) {
        let _ = writeln!(s, "# mold {} {}\no panel_{}", panel.mold, panel.kind, panel.id);
        for p in &m.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &m.triangles {
            let _ = writeln!(s, "f {} {} {}", base + t[0] as usize, base + t[1] as usize, base + t[2] as usize);
        }
        base += m.positions.len();
    }
    s
}

/// A panel's share of the cost: its panel cost plus its mold's cost split over the mold's panels
/// (so the column sums to `total_cost`).
fn panel_cost(sol: &Solution, i: usize) -> f64 {
    let r = &sol.report;
    let p = &r.panels[i];
    let n = r.molds.get(p.mold).map_or(1, |m| m.panel_count.max(1));
    r.cost_table.panel(&p.kind) + r.cost_table.mold(&p.kind) / n as f64
}

/// The schedule: one row per panel with the SPEC columns.
pub fn schedule_csv(sol: &Solution) -> String {
    let mut s = String::from("panel_id,segment,mold_id,type,area_m2,max_divergence_mm,max_kink_deg,max_deviation_mm,centroid_x,centroid_y,centroid_z,cost\n");
    for (i, p) in sol.report.panels.iter().enumerate() {
        let c = sol.panel_meshes.get(i).map_or(DVec3::ZERO, |m| {
            m.positions.iter().copied().sum::<DVec3>() / m.positions.len().max(1) as f64
        });
        let _ = writeln!(s, "{},{},{},{},{},{},{},{},{},{},{},{}", p.id, p.segment, p.mold, p.kind, p.area_m2,
            p.max_divergence_mm, p.max_kink_deg, p.max_deviation_mm, c.x, c.y, c.z, panel_cost(sol, i));
    }
    s
}

/// The page's colour for a mold type (also in `www/colors.js`), linear RGB.
fn type_colour(t: &str) -> [f64; 3] {
    let srgb = match t {
        "plane" => [0.62, 0.71, 0.80],
        "cylinder" => [0.36, 0.70, 0.42],
        "cone" => [0.20, 0.65, 0.65],
        "paraboloid" => [0.95, 0.62, 0.25],
        "torus" => [0.58, 0.42, 0.78],
        "cubic" => [0.88, 0.35, 0.33],
        _ => [0.55, 0.22, 0.35],
    };
    srgb.map(|c: f64| c.powf(2.2))
}

/// A GLB: one mesh and node per panel (positions relative to the model centre, which is the
/// root node's translation, so f32 keeps precision), one material per mold type.
pub fn glb(project: &Project, sol: &Solution) -> Vec<u8> {
    let _ = project;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in sol.panel_meshes.iter().flat_map(|m| &m.positions) {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let c = if lo.is_finite() { (lo + hi) * 0.5 } else { DVec3::ZERO };
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes, mut nodes) = (vec![], vec![], vec![], vec![]);
    let mut types: Vec<String> = Vec::new();
    for (i, m) in sol.panel_meshes.iter().enumerate() {
        let kind = sol.report.panels.get(i).map_or("custom", |p| p.kind.as_str()).to_string();
        let mat = types.iter().position(|t| *t == kind).unwrap_or_else(|| {
            types.push(kind.clone());
            types.len() - 1
        });
        let (mut plo, mut phi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        let off = bin.len();
        for p in &m.positions {
            let q = (*p - c).as_vec3().to_array();
            for k in 0..3 {
                plo[k] = plo[k].min(q[k]);
                phi[k] = phi[k].max(q[k]);
                bin.extend_from_slice(&q[k].to_le_bytes());
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": bin.len() - off, "target": 34962}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5126, "count": m.positions.len(),
            "type": "VEC3", "min": plo, "max": phi}));
        let off = bin.len();
        for t in &m.triangles {
            for v in t {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        views.push(json!({"buffer": 0, "byteOffset": off, "byteLength": bin.len() - off, "target": 34963}));
        accessors.push(json!({"bufferView": views.len() - 1, "componentType": 5125, "count": m.triangles.len() * 3, "type": "SCALAR"}));
        meshes.push(json!({"name": format!("panel_{i}"), "primitives": [{"attributes": {"POSITION": accessors.len() - 2},
            "indices": accessors.len() - 1, "material": mat}]}));
        nodes.push(json!({"name": format!("panel_{i}"), "mesh": i}));
    }
    let children: Vec<usize> = (1..=nodes.len()).collect();
    let mut all_nodes = vec![json!({"name": "paneling", "translation": c.to_array(), "children": children})];
    all_nodes.extend(nodes);
    let materials: Vec<_> = types.iter().map(|t| {
        let [r, g, b] = type_colour(t);
        json!({"name": t, "doubleSided": true, "pbrMetallicRoughness": {"baseColorFactor": [r, g, b, 1.0], "metallicFactor": 0.1, "roughnessFactor": 0.4}})
    }).collect();
    let doc = json!({"asset": {"version": "2.0", "generator": "paneling"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": all_nodes, "meshes": meshes, "materials": materials, "accessors": accessors, "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}]});
    let mut js = serde_json::to_vec(&doc).expect("gltf serialises");
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}
