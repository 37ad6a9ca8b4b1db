//! The page's wasm API: a thin wasm-bindgen face over [`crate::render::Renderer`]. The JS
//! shell owns the event handling and the render loop; this owns the GPU.

use wasm_bindgen::prelude::*;

use crate::render::{Material, Mode, Renderer};

/// The renderer as JS sees it.
#[wasm_bindgen]
pub struct Viewer {
    r: Renderer,
}

/// Creates the viewer on `canvas`: WebGPU when the browser gives an adapter (unless
/// `force_webgl2`), WebGL2 otherwise.
#[wasm_bindgen]
pub async fn create_viewer(canvas: web_sys::HtmlCanvasElement, force_webgl2: bool) -> Result<Viewer, JsError> {
    let r = Renderer::new(canvas, force_webgl2).await.map_err(|e| JsError::new(&e))?;
    Ok(Viewer { r })
}

#[wasm_bindgen]
impl Viewer {
    /// `"webgpu"` or `"webgl2"`.
    pub fn backend(&self) -> String {
        self.r.backend().to_string()
    }
    /// Samples per pixel of the frames: 4 (MSAA) or 1.
    pub fn samples(&self) -> u32 {
        self.r.samples()
    }
    /// 4 asks for 4× MSAA (granted where the adapter allows it), 1 turns it off.
    pub fn set_samples(&mut self, samples: u32) {
        self.r.set_samples(samples);
    }
    /// Why the adapter refuses 4× MSAA, or undefined.
    pub fn msaa_refused(&self) -> Option<String> {
        self.r.tier.msaa_refused.clone()
    }
    /// The lights of the current view (a debug hook for tests): `[key xyz, key intensity, fill
    /// xyz, fill intensity, sky rgb, back-face factor, ground rgb, specular, shininess]`, linear
    /// colours, world directions towards the lights; the formula is `lit()` in
    /// shaders/common.wgsl.
    pub fn lighting(&self) -> Vec<f32> {
        self.r.lighting().to_vec()
    }
    /// The eye position (relative to the model centre).
    pub fn eye(&self) -> Vec<f32> {
        self.r.camera.eye().to_array().to_vec()
    }
    /// 0 matte, 1 glass, 2 metal (the colour modes' material).
    pub fn set_material(&mut self, material: u32) {
        self.r.view.material = match material {
            1 => Material::Glass,
            2 => Material::Metal,
            _ => Material::Matte,
        };
    }
    /// The ground disc and the model's contact shadow.
    pub fn set_ground(&mut self, on: bool) {
        self.r.view.ground = on;
    }
    /// Starts an image of the view at `scale` × the canvas size (PNG export); poll it with
    /// [`Viewer::poll_image`].
    pub fn begin_image(&mut self, scale: u32, transparent: bool) -> Result<(), JsError> {
        self.r.begin_image(scale, transparent).map_err(|e| JsError::new(&e))
    }
    /// Null while the image is being read back; then `{width, height, rgba}` (a Uint8Array of
    /// RGBA rows, top first), once.
    pub fn poll_image(&mut self) -> Result<JsValue, JsError> {
        match self.r.poll_image() {
            None => Ok(JsValue::NULL),
            Some(Err(e)) => Err(JsError::new(&e)),
            Some(Ok(img)) => {
                let o = js_sys::Object::new();
                let set = |k: &str, v: &JsValue| js_sys::Reflect::set(&o, &JsValue::from_str(k), v).map(|_| ());
                set("width", &JsValue::from(img.width)).and(set("height", &JsValue::from(img.height)))
                    .and(set("rgba", &js_sys::Uint8Array::from(&img.rgba[..])))
                    .map_err(|_| JsError::new("cannot build the image object"))?;
                Ok(o.into())
            }
        }
    }
    /// Frames presented so far.
    pub fn frames(&self) -> u32 {
        self.r.frames
    }
    /// Resizes the drawing buffer (device pixels).
    pub fn resize(&mut self, width: u32, height: u32) {
        self.r.resize(width, height);
    }
    /// Uploads panels and seams (typed arrays from the worker's render geometry).
    pub fn set_panels(&mut self, positions: &[f32], normals: &[f32], indices: &[u32], tri_panel: &[u32],
        seam_lines: &[f32], seam_sharp: &[u8]) {
        self.r.set_panels(positions, normals, indices, tri_panel, seam_lines, seam_sharp);
    }
    /// Uploads the reference surface (the ghost).
    pub fn set_surface(&mut self, positions: &[f32], normals: &[f32], indices: &[u32]) {
        self.r.set_surface(positions, normals, indices);
    }
    /// RGBA per panel, display (sRGB) values in 0..1.
    pub fn set_panel_colors(&mut self, rgba: &[f32]) {
        self.r.set_panel_colors(rgba);
    }
    /// Per-vertex scalar for the heat map, with its colour range.
    pub fn set_scalar(&mut self, values: &[f32], min: f32, max: f32) {
        self.r.set_scalar(values, min, max);
    }
    /// 0 colour, 1 heat map, 2 reflection lines.
    pub fn set_mode(&mut self, mode: u32) {
        self.r.view.mode = match mode {
            1 => Mode::Heat,
            2 => Mode::Zebra,
            _ => Mode::Colour,
        };
    }
    /// Highlights a panel (-1: none).
    pub fn set_selected(&mut self, panel: i32) {
        self.r.view.selected = panel;
    }
    pub fn set_ghost(&mut self, on: bool) {
        self.r.view.ghost = on;
    }
    pub fn set_seams(&mut self, on: bool) {
        self.r.view.seams = on;
    }
    /// The cylinder and cone panels' axes: two xyz points per segment, relative to the centre.
    pub fn set_axes(&mut self, axis_lines: &[f32]) {
        self.r.set_axes(axis_lines);
    }
    pub fn set_show_axes(&mut self, on: bool) {
        self.r.view.axes = on;
    }
    pub fn set_zebra_stripes(&mut self, n: f32) {
        self.r.view.zebra_stripes = n;
    }
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.r.camera.orbit(dx, dy);
    }
    pub fn pan(&mut self, dx: f32, dy: f32) {
        let h = self.r.size().1 as f32;
        self.r.camera.pan(dx, dy, h);
    }
    pub fn zoom(&mut self, factor: f32) {
        self.r.camera.zoom(factor);
    }
    /// Frames a model of bounding radius `radius` around the centre (80% of the canvas),
    /// keeping the view direction.
    pub fn fit(&mut self, radius: f32) {
        self.r.fit(radius);
    }
    /// The opening view of a new model: three-quarter from a little above eye height, fitted.
    pub fn home(&mut self, radius: f32) {
        self.r.home(radius);
    }
    /// The panel under drawing-buffer pixel (x, y), or -1.
    pub fn pick(&self, x: f32, y: f32) -> i32 {
        self.r.pick(x, y).map_or(-1, |p| p as i32)
    }
    /// `[tx, ty, tz, distance, yaw, pitch]`, for saving the view.
    pub fn camera(&self) -> Vec<f32> {
        let c = &self.r.camera;
        vec![c.target.x, c.target.y, c.target.z, c.distance, c.yaw, c.pitch]
    }
    pub fn set_camera(&mut self, v: &[f32]) {
        if let [x, y, z, d, yaw, pitch] = *v {
            let c = &mut self.r.camera;
            c.target = glam::Vec3::new(x, y, z);
            c.distance = d;
            c.yaw = yaw;
            c.pitch = pitch;
        }
    }
    /// Draws and presents one frame; false when the surface had none to give.
    pub fn render(&mut self) -> bool {
        self.r.render()
    }
}
