//! The renderer's capability tier, asked of the adapter once: which backend, the largest
//! texture side, and whether 4× MSAA is allowed for the colour and depth formats (a fallback to
//! one sample where the adapter refuses it). Every capability check of the renderer reads this.

use super::pipelines::DEPTH_FORMAT;

/// What the adapter allows.
#[derive(Debug, Clone)]
pub struct Tier {
    /// `"webgpu"` or `"webgl2"`.
    pub backend: &'static str,
    /// The largest texture width or height (the canvas and the PNG export are clamped to it).
    pub max_dim: u32,
    /// Samples per pixel the adapter allows for the colour and depth formats: 4 or 1.
    pub max_samples: u32,
    /// Why 4× MSAA is refused, when it is.
    pub msaa_refused: Option<String>,
}

impl Tier {
    /// Asks `adapter` about `format` (the colour target's) and the depth format.
    pub fn new(adapter: &wgpu::Adapter, format: wgpu::TextureFormat, max_dim: u32) -> Tier {
        let backend = match adapter.get_info().backend {
            wgpu::Backend::BrowserWebGpu => "webgpu",
            _ => "webgl2",
        };
        let x4 = wgpu::TextureFormatFeatureFlags::MULTISAMPLE_X4 | wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE;
        let colour = adapter.get_texture_format_features(format).flags.contains(x4);
        let depth = adapter.get_texture_format_features(DEPTH_FORMAT).flags.contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_X4);
        let msaa_refused = match (colour, depth) {
            (true, true) => None,
            (false, _) => Some(format!("the adapter allows no 4× MSAA for {format:?}")),
            (_, false) => Some(format!("the adapter allows no 4× MSAA for {DEPTH_FORMAT:?}")),
        };
        if let Some(why) = &msaa_refused {
            web_sys::console::warn_1(&format!("{why}: drawing with one sample per pixel").into());
        }
        Tier { backend, max_dim, max_samples: if msaa_refused.is_none() { 4 } else { 1 }, msaa_refused }
    }

    /// The sample count to use for a request of `wanted` (1 or 4): the most the adapter allows.
    pub fn samples(&self, wanted: u32) -> u32 {
        if wanted >= 4 { self.max_samples } else { 1 }
    }
}
