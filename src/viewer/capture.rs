//! Screenshots of the viewer.
//!
//! A window surface cannot be read back everywhere (the GL backend's has no
//! `COPY_SRC`), so the whole-window shot repaints the same egui frame into
//! an offscreen texture of the surface's format and reads that; the 3-D
//! view alone is rendered once more through the renderer's own readback.

use std::path::{Path, PathBuf};

use crate::render::RenderError;

/// Read a 2-D texture (RGBA8 or BGRA8, `COPY_SRC`) back as tightly packed
/// RGBA8 rows, top first.
pub fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Result<Vec<u8>, RenderError> {
    let (width, height) = (texture.width(), texture.height());
    let row = width * 4;
    let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("screenshot readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("screenshot") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
    );
    queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
    rx.recv().map_err(|e| RenderError::Gpu(e.to_string()))?.map_err(|e| RenderError::Gpu(e.to_string()))?;
    let mut out = Vec::with_capacity((row * height) as usize);
    {
        let data = slice.get_mapped_range().map_err(|e| RenderError::Gpu(e.to_string()))?;
        for chunk in data.chunks(padded as usize).take(height as usize) {
            out.extend_from_slice(&chunk[..row as usize]);
        }
    }
    buffer.unmap();
    if matches!(texture.format(), wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb) {
        bgra_to_rgba(&mut out);
    }
    Ok(out)
}

/// Swap the red and blue channels of RGBA8/BGRA8 pixels in place.
pub fn bgra_to_rgba(pixels: &mut [u8]) {
    for p in pixels.chunks_exact_mut(4) {
        p.swap(0, 2);
    }
}

/// The two files of one screenshot: `PATH` (whole window) and
/// `STEM_3d.png` beside it (the 3-D view alone).
pub fn paths_for(window_shot: &Path) -> (PathBuf, PathBuf) {
    let stem = window_shot.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "view".into());
    (window_shot.to_path_buf(), window_shot.with_file_name(format!("{stem}_3d.png")))
}

/// A file name for the screenshot key: `out/view_SCENARIO_T.png`.
pub fn key_path(out_dir: &Path, scenario_stem: &str, time: f64, n: u32) -> PathBuf {
    let suffix = if n == 0 { String::new() } else { format!("_{n}") };
    out_dir.join(format!("view_{scenario_stem}_{time:07.2}s{suffix}.png"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bgra_swaps_red_and_blue() {
        let mut p = [1, 2, 3, 4, 5, 6, 7, 8];
        bgra_to_rgba(&mut p);
        assert_eq!(p, [3, 2, 1, 4, 7, 6, 5, 8]);
    }

    #[test]
    fn screenshot_names() {
        let (ui, view) = paths_for(Path::new("out/view.png"));
        assert_eq!((ui.to_str(), view.to_str()), (Some("out/view.png"), Some("out/view_3d.png")));
        assert_eq!(key_path(Path::new("out"), "test1", 12.5, 0), Path::new("out/view_test1_0012.50s.png"));
        assert_eq!(key_path(Path::new("out"), "test1", 12.5, 2), Path::new("out/view_test1_0012.50s_2.png"));
    }
}
