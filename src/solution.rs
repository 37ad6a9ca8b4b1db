//! A paneling solution: the mold depot, each panel's mold and rigid motion, and the curve
//! network's displacement. Everything the report says is computed from this plus the problem.

use glam::DVec3;

use crate::geom::sampling::normal_on_side_within;
use crate::molds::{project_world, MoldType, Motion, Shape};
use crate::problem::Problem;

/// Below this distance (metres) a curve point counts as lying on an analytic panel.
const SNAP_M: f64 = 1e-7;

/// One mold of the depot.
#[derive(Debug, Clone)]
pub struct Mold {
    pub shape: Shape,
}

impl Mold {
    pub fn kind(&self) -> MoldType {
        self.shape.kind
    }
    pub fn custom() -> Mold {
        Mold { shape: Shape { kind: MoldType::Custom, params: vec![] } }
    }
}

/// One panel: segment `segment` cut from mold `mold`, placed by `motion`.
#[derive(Debug, Clone)]
pub struct Panel {
    pub segment: usize,
    pub mold: usize,
    pub motion: Motion,
}

#[derive(Debug, Clone)]
pub struct Paneling {
    pub molds: Vec<Mold>,
    /// In segment order: panel i cuts segment i.
    pub panels: Vec<Panel>,
    /// Per layout edge, per sample: displacement of the curve point along F's normal (model units).
    pub offsets: Vec<Vec<f64>>,
    /// Explicit curve points per layout edge and sample, replacing `problem.edges` + `offsets`
    /// (used by rationalisations whose curve network is not on F, e.g. planar-quad meshes).
    pub curve_points: Option<Vec<Vec<DVec3>>>,
}

impl Paneling {
    /// The trivial valid solution: every panel custom.
    pub fn all_custom(problem: &Problem) -> Paneling {
        let n = problem.layout.faces.len();
        Paneling {
            molds: (0..n).map(|_| Mold::custom()).collect(),
            panels: (0..n).map(|f| Panel { segment: f, mold: f, motion: Motion::identity() }).collect(),
            offsets: problem.edges.iter().map(|e| vec![0.0; e.curve_points.len()]).collect(),
            curve_points: None,
        }
    }

    pub fn panel_kind(&self, i: usize) -> MoldType {
        self.molds[self.panels[i].mold].kind()
    }

    /// Closest point on panel `i` to world point `q`, and the panel's unit normal there,
    /// oriented to F's front side.
    pub fn project(&self, problem: &Problem, i: usize, q: DVec3) -> (DVec3, DVec3) {
        let panel = &self.panels[i];
        let centre = problem.segments[panel.segment].fan.centre;
        match self.molds[panel.mold].kind() {
            MoldType::Custom => {
                let h = problem.surface.closest(q);
                (h.point, normal_on_side_within(&problem.surface, h.point, centre, 0.0))
            }
            _ => {
                // Oriented by F's normal at the segment's centre: a panel turns by far less
                // than 90° over its segment, so the sign is never ambiguous.
                let (p, n) = project_world(&self.molds[panel.mold].shape, &panel.motion, q);
                let front = problem.segments[panel.segment].centre_normal;
                // A point within 0.1 µm of the panel is reported as lying on it: it does (SPEC's
                // on-surface tolerance is 1 µm), and the direction of a sub-ulp offset c − p is
                // rounding noise that no closest-point test can judge.
                let p = if (p - q).length() < SNAP_M / problem.metres_per_unit { q } else { p };
                (p, if n.dot(front) < 0.0 { -n } else { n })
            }
        }
    }

    /// Curve point `k` of edge `e`, displaced with the curve network.
    pub fn curve_point(&self, problem: &Problem, e: usize, k: usize) -> DVec3 {
        if let Some(c) = &self.curve_points {
            return c[e][k];
        }
        let site = &problem.edges[e];
        site.curve_points[k] + site.normals[k] * self.offsets[e][k]
    }

    /// Number of panels per mold.
    pub fn reuse(&self) -> Vec<usize> {
        let mut c = vec![0; self.molds.len()];
        for p in &self.panels {
            c[p.mold] += 1;
        }
        c
    }

    /// Total cost: Σ molds + Σ panels (molds without panels are not built and cost nothing).
    pub fn cost(&self, problem: &Problem) -> f64 {
        let reuse = self.reuse();
        let molds: f64 = self.molds.iter().zip(&reuse).filter(|(_, &r)| r > 0).map(|(m, _)| problem.costs.mold(m.kind().name())).sum();
        let panels: f64 = (0..self.panels.len()).map(|i| problem.costs.panel(self.panel_kind(i).name())).sum();
        molds + panels
    }

    /// Drops molds no panel uses and renumbers; planar panels all share one plane mold.
    pub fn compact(&mut self) {
        let reuse = self.reuse();
        let mut map = vec![usize::MAX; self.molds.len()];
        let mut molds = Vec::new();
        let mut plane: Option<usize> = None;
        for (m, mold) in self.molds.iter().enumerate() {
            if reuse[m] == 0 {
                continue;
            }
            if mold.kind() == MoldType::Plane {
                if let Some(p) = plane {
                    map[m] = p;
                    continue;
                }
                plane = Some(molds.len());
            }
            map[m] = molds.len();
            molds.push(mold.clone());
        }
        for p in &mut self.panels {
            p.mold = map[p.mold];
        }
        self.molds = molds;
    }
}

impl Paneling {
    /// A triangle mesh of panel `i` over its segment at fan resolution `m`: every vertex is on
    /// the panel's surface (world coordinates).
    pub fn panel_mesh(&self, problem: &Problem, i: usize, m: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let fan = &problem.segments[self.panels[i].segment].fan;
        let (verts, tris) = fan.mesh(m);
        let verts = verts.into_iter().map(|x| self.project(problem, i, x).0).collect();
        (verts, tris)
    }
}

/// Area of a triangle mesh.
pub fn mesh_area(verts: &[DVec3], tris: &[[u32; 3]]) -> f64 {
    tris.iter()
        .map(|t| 0.5 * (verts[t[1] as usize] - verts[t[0] as usize]).cross(verts[t[2] as usize] - verts[t[0] as usize]).length())
        .sum()
}
