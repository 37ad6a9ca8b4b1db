//! Quality: the measures of SPEC section 4 (divergence, kink, deviation), sharp feature
//! detection, importance (visibility from paths), and the checker of reports.

pub mod metrics;
pub mod check;
pub mod sharp;
pub mod importance;
