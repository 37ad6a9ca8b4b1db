//! WebAssembly bindings (wasm32 only). One crate, two builds:
//!
//! - the **worker** build (no `viewer` feature) exports [`worker::Session`]: load an example,
//!   files or a project, solve with progress, hand back the report JSON and the render geometry
//!   as typed arrays ([`geometry`]), produce the exports, and compare the solver with the
//!   planar-quad and strips rationalisations ([`compare`]), and the frontier's points, merge and
//!   the showing of a stored paneling without a solve ([`frontier`]), and one solve split over
//!   the page's workers ([`shards`]);
//! - the **page** build (`--features viewer`) exports [`viewer::Viewer`], the wgpu renderer glue,
//!   and leaves the solver out so the page's wasm holds only the renderer.
//!
//! Both install a panic hook that logs to the console (console_error_panic_hook) and keeps the
//! message, so JS can show it after the trap ([`last_panic`]).

use std::cell::RefCell;

use wasm_bindgen::prelude::*;

#[cfg(not(feature = "viewer"))]
pub mod compare;
#[cfg(not(feature = "viewer"))]
pub mod frontier;
#[cfg(not(feature = "viewer"))]
pub mod geometry;
#[cfg(not(feature = "viewer"))]
mod schedule;
#[cfg(not(feature = "viewer"))]
pub mod shards;
#[cfg(not(feature = "viewer"))]
pub mod worker;

#[cfg(feature = "viewer")]
pub mod viewer;

thread_local! {
    static LAST_PANIC: RefCell<Option<String>> = const { RefCell::new(None) };
}

/// Installs the panic hook; wasm-bindgen runs this when the module is instantiated.
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        console_error_panic_hook::hook(info);
        let msg = match info.payload().downcast_ref::<&str>() {
            Some(s) => s.to_string(),
            None => info.payload().downcast_ref::<String>().cloned().unwrap_or_else(|| "panic".into()),
        };
        let at = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        LAST_PANIC.with(|p| *p.borrow_mut() = Some(format!("{msg}{at}")));
    }));
}

/// The message of the last panic (the wasm instance is unusable after one), if any.
#[wasm_bindgen]
pub fn last_panic() -> Option<String> {
    LAST_PANIC.with(|p| p.borrow().clone())
}

/// Panics on purpose: lets the page's tests check that a worker panic is shown and recovered.
#[wasm_bindgen]
pub fn debug_panic() {
    panic!("debug panic requested by the page");
}

/// The crate version, shown in the page footer.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
