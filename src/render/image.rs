//! Offscreen images for the PNG export: the current view drawn at `scale` × the canvas size
//! into its own texture (multisampled like the frames), copied into a buffer and mapped
//! without blocking. [`Renderer::begin_image`] starts it; the page polls
//! [`Renderer::poll_image`] between tasks until the pixels are there, then takes them as RGBA
//! rows, top first (un-premultiplied where the background is transparent).

use std::cell::Cell;
use std::rc::Rc;

use super::{Renderer, Targets};

/// An image being read back.
pub struct Pending {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    bgra: bool,
    transparent: bool,
    /// None while mapping; then whether it mapped.
    mapped: Rc<Cell<Option<bool>>>,
}

/// The pixels of a finished image.
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

/// Samples of the multisampled target beyond which an image is drawn with one sample per
/// pixel (a 4× image is supersampled already): keeps the export's memory in bounds.
const MAX_SAMPLES: u64 = 48 << 20;

impl Renderer {
    /// Starts drawing the view at `scale` × the canvas size (1 to 8), on a transparent
    /// background when `transparent`.
    pub fn begin_image(&mut self, scale: u32, transparent: bool) -> Result<(), String> {
        if !(1..=8).contains(&scale) {
            return Err(format!("image scale {scale}: expected 1 to 8"));
        }
        if self.image.is_some() {
            return Err("an image is being made already".into());
        }
        let (w, h) = (self.config.width * scale, self.config.height * scale);
        let max = self.tier.max_dim;
        if w > max || h > max {
            return Err(format!("a {scale}× image is {w} × {h} px, over this GPU's {max} px texture limit: pick a smaller scale"));
        }
        let format = self.config.format;
        let mut samples = self.pipes.samples;
        if samples > 1 && u64::from(w) * u64::from(h) * u64::from(samples) > MAX_SAMPLES {
            samples = 1;
        }
        let pipes_samples = self.pipes.samples;
        if samples != pipes_samples {
            self.set_samples(samples);
        }
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("image"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let targets = Targets::new(&self.device, format, samples, w, h);
        let padded_row = (w * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("image readback"),
            size: u64::from(padded_row) * u64::from(h),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let camera = self.camera;
        self.write_uniforms(&camera, transparent);
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("image") });
        self.encode(&mut enc, &texture.create_view(&Default::default()), &targets, transparent);
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded_row), rows_per_image: Some(h) },
            },
            wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
        );
        self.queue.submit([enc.finish()]);
        if samples != pipes_samples {
            self.set_samples(pipes_samples);
        }
        let mapped = Rc::new(Cell::new(None));
        let flag = mapped.clone();
        buffer.slice(..).map_async(wgpu::MapMode::Read, move |r| flag.set(Some(r.is_ok())));
        let bgra = matches!(format, wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb);
        self.image = Some(Pending { buffer, width: w, height: h, padded_row, bgra, transparent, mapped });
        Ok(())
    }

    /// Polls the image begun by [`Renderer::begin_image`]: None while it is being read back,
    /// then the image (or why it failed), once.
    pub fn poll_image(&mut self) -> Option<Result<Image, String>> {
        let p = self.image.as_ref()?;
        let _ = self.device.poll(wgpu::PollType::Poll);
        let ok = p.mapped.get()?;
        let p = self.image.take()?;
        if !ok {
            return Some(Err("the GPU could not read the image back".into()));
        }
        let (w, h) = (p.width as usize, p.height as usize);
        let mut rgba = Vec::with_capacity(w * h * 4);
        match p.buffer.slice(..).get_mapped_range() {
            Ok(data) => {
                for row in data.chunks_exact(p.padded_row as usize).take(h) {
                    rgba.extend_from_slice(&row[..w * 4]);
                }
            }
            Err(e) => return Some(Err(format!("the image's pixels cannot be read: {e}"))),
        }
        p.buffer.unmap();
        for px in rgba.chunks_exact_mut(4) {
            if p.bgra {
                px.swap(0, 2);
            }
            // Blending over a cleared transparent target leaves colours premultiplied.
            let a = px[3];
            if p.transparent && a > 0 && a < 255 {
                for c in &mut px[..3] {
                    *c = ((u32::from(*c) * 255 + u32::from(a) / 2) / u32::from(a)).min(255) as u8;
                }
            }
        }
        Some(Ok(Image { width: p.width, height: p.height, rgba }))
    }
}
