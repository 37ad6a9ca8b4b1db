//! What the depot search starts from: every segment's local fits (a map stage, see
//! [`super::stages`]), assembled with the common reference normals, the acceptance sites at a
//! threshold share, the fits' badness there, the coarse samples and the signature index.
//! Assembly is a pure function of the problem, the fits and the share, so every worker of the
//! page that holds the same fits builds the same [`Prepared`].

use std::sync::Arc;

use glam::DVec3;

use crate::io::error::Error;
use crate::molds::{project_world, LocalFrame, MoldType};
use crate::problem::Problem;

use super::accept::{build_sites, site_geometry, SegmentSites, SiteGeometry, Tolerance};
use super::candidates::{best_fit, Coarse, SegmentFits, SigIndex};
use super::rejudge::FitErrors;
use super::depot::DepotSettings;
use super::stages::{Done, Job, Mapper};
use super::Progress;

/// The enabled analytic types of a problem, in ladder order.
pub fn enabled_types(problem: &Problem) -> Vec<MoldType> {
    MoldType::ALL.into_iter().filter(|t| *t != MoldType::Custom && problem.types.iter().any(|n| n == t.name())).collect()
}

/// Everything the depot search computed, for reuse by baselines and warm starts. What does not
/// depend on the share (the coarse samples, the signature index, the sites' geometry) and the
/// fits' errors are shared between the fits prepared at several shares ([`Prepared::with_share`]).
pub struct Prepared {
    pub types: Vec<MoldType>,
    pub sites: Vec<SegmentSites>,
    pub tol: Tolerance,
    pub fits: Vec<SegmentFits>,
    pub coarse: Arc<Vec<Coarse>>,
    /// The own-fit signatures by type, for the registration pair queries.
    pub index: Arc<SigIndex>,
    /// Per edge and sample, the common reference normal and what the sites take from F.
    pub geometry: Arc<Vec<Vec<SiteGeometry>>>,
    /// The fits' errors at `tol`'s share, for rating them at other kink limits.
    pub fit_errors: Arc<FitErrors>,
}

/// The local fits of every segment (the `fits` map stage on `mapper`), assembled at the
/// settings' share.
pub async fn prepare(problem: &Problem, settings: &DepotSettings, progress: &mut dyn Progress, span: (f64, f64), mapper: &dyn Mapper) -> Result<Prepared, Error> {
    let types = enabled_types(problem);
    let job = Job::Fits { types: types.clone(), segments: (0..problem.layout.faces.len()).collect() };
    let Done::Fits(fits) = mapper.map(problem, None, job, progress, span).await? else { unreachable!("a fits job returns fits") };
    // The candidate share first: the registrations that need it come first.
    mapper.context(problem, &fits, &[settings.candidate_share, settings.share]);
    Ok(Prepared::assemble(problem, types, fits, settings.share))
}

impl Prepared {
    /// The local `fits` of `types` (in segment order) judged at threshold `share`: the common
    /// reference normal at each seam sample (the mean of the two segments' best fits), the
    /// acceptance sites, each fit's badness, the coarse samples and the signature index.
    pub fn assemble(problem: &Problem, types: Vec<MoldType>, mut fits: Vec<SegmentFits>, share: f64) -> Prepared {
        let tol = Tolerance::new(problem, share);
        let reference = |e: usize, k: usize| -> DVec3 {
            let edge = &problem.layout.edges[e];
            let c = problem.edges[e].curve_points[k];
            let mut sum = DVec3::ZERO;
            for (slot, &f) in edge.faces.iter().enumerate() {
                let f = f as usize;
                let front = problem.edges[e].side_normals[slot][k];
                let n = match best_fit(&fits[f]) {
                    Some(fit) => project_world(&fit.shape, &fit.motion, c).1,
                    None => front,
                };
                sum += if n.dot(front) < 0.0 { -n } else { n };
            }
            sum.normalize_or_zero()
        };
        let geometry = site_geometry(problem, &reference);
        let sites = build_sites(problem, &tol, &geometry);
        let fit_errors = FitErrors::rate(problem, &mut fits, &sites);
        let index = SigIndex::build(&fits, types.len());
        Prepared { types, sites, tol, fits, coarse: Arc::new(Coarse::build(problem)), geometry: Arc::new(geometry), index: Arc::new(index), fit_errors: Arc::new(fit_errors) }
    }

    /// Segment `f`'s own fit of type `ti` as a registration anchor: its panel frame in mold
    /// coordinates (see `candidates::coverage`), None without a fit or a frame.
    pub fn anchor(&self, ti: usize, f: usize) -> Option<LocalFrame> {
        let fits = &self.fits[f];
        Some(fits.frames[ti]?.moved(&fits.fits[ti].as_ref()?.motion.inverse()))
    }

    /// The same fits judged with another threshold share (a relaxed discrete step), or at the
    /// limits of another problem that differs from this one's at most in its kink limits (a
    /// warm re-solve): equal to [`Prepared::assemble`] of the same fits.
    pub fn with_share(&self, problem: &Problem, share: f64) -> Prepared {
        let tol = Tolerance { share, ..self.tol };
        let mut fits = self.fits.clone();
        let sites = build_sites(problem, &tol, &self.geometry);
        // The kept errors rate the fits at the new allowances (in full where the sites moved).
        let fit_errors = match self.fit_errors.rerate(&mut fits, &sites) {
            Some(()) => Arc::clone(&self.fit_errors),
            None => Arc::new(FitErrors::rate(problem, &mut fits, &sites)),
        };
        Prepared { types: self.types.clone(), sites, tol, fits, coarse: Arc::clone(&self.coarse), geometry: Arc::clone(&self.geometry), index: Arc::clone(&self.index), fit_errors }
    }
}
