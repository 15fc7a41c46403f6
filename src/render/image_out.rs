//! Turning float render targets into 8-bit images.

/// Composites premultiplied RGBA32F pixels (bottom row first, as GL reads them) over an opaque
/// `background` and returns top-row-first RGBA8, each channel `round(clamp(c, 0, 1) * 255)`.
pub fn premultiplied_to_rgba8(
    pixels: &[f32],
    width: u32,
    height: u32,
    background: [f32; 3],
) -> Vec<u8> {
    let (w, h) = (width as usize, height as usize);
    let mut out = vec![0u8; w * h * 4];
    for y in 0..h {
        let src_row = &pixels[(h - 1 - y) * w * 4..(h - y) * w * 4];
        let dst_row = &mut out[y * w * 4..(y + 1) * w * 4];
        for (s, d) in src_row.chunks_exact(4).zip(dst_row.chunks_exact_mut(4)) {
            let a = s[3].clamp(0.0, 1.0);
            for c in 0..3 {
                let v = s[c] + background[c] * (1.0 - a);
                d[c] = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
            }
            d[3] = 255;
        }
    }
    out
}

/// Flips RGBA8 rows (GL's bottom-first order to top-first, or back).
pub fn flip_rows_rgba8(pixels: &[u8], width: u32, height: u32) -> Vec<u8> {
    let row = width as usize * 4;
    let mut out = Vec::with_capacity(pixels.len());
    for y in (0..height as usize).rev() {
        out.extend_from_slice(&pixels[y * row..(y + 1) * row]);
    }
    out
}

/// Writes top-row-first RGBA8 as a PNG.
pub fn write_png(
    path: &std::path::Path,
    rgba: &[u8],
    width: u32,
    height: u32,
) -> anyhow::Result<()> {
    use anyhow::Context as _;
    let img = image::RgbaImage::from_raw(width, height, rgba.to_vec())
        .context("image buffer has the wrong size")?;
    img.save_with_format(path, image::ImageFormat::Png)
        .with_context(|| {
            format!(
                "cannot write {}; check the folder exists and is writable",
                path.display()
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_and_flip() {
        // 1×2: bottom pixel half-transparent red, top pixel empty.
        let px = [0.5, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0];
        let out = premultiplied_to_rgba8(&px, 1, 2, [1.0, 1.0, 1.0]);
        // Top row first: the empty pixel shows the white background.
        assert_eq!(&out[0..4], &[255, 255, 255, 255]);
        assert_eq!(&out[4..8], &[255, 128, 128, 255]);
        assert_eq!(flip_rows_rgba8(&out, 1, 2)[0..4], out[4..8]);
    }
}
