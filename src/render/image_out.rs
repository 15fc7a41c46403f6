//! Turning float render targets into 8-bit images.

/// The finished base buffer (RGBA32F, bottom row first, as GL reads it) as top-row-first
/// RGBA8: each colour channel `round(clamp(c, 0, 1) * 255)`, alpha 255.
///
/// The base buffer is cleared to (background, 1) and the output buffer is blended onto it with
/// SRC_ALPHA / ONE_MINUS_SRC_ALPHA (reference §2.15), so its RGB already *is* the image over
/// the background; its alpha is no coverage to composite again (FluoRender's `ReadPixels`
/// copies the RGB as it is). Every 8-bit output (PNG, movie frames, screenshots) goes through
/// here, and the desktop's `present.frag` shows the same RGB.
pub fn base_to_rgba8(pixels: &[f32], width: u32, height: u32) -> Vec<u8> {
    let (w, h) = (width as usize, height as usize);
    let mut out = vec![0u8; w * h * 4];
    for y in 0..h {
        let src_row = &pixels[(h - 1 - y) * w * 4..(h - y) * w * 4];
        let dst_row = &mut out[y * w * 4..(y + 1) * w * 4];
        for (s, d) in src_row.chunks_exact(4).zip(dst_row.chunks_exact_mut(4)) {
            for c in 0..3 {
                d[c] = (s[c].clamp(0.0, 1.0) * 255.0).round() as u8;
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
    fn base_rgb_is_the_image_and_rows_flip() {
        // 1×2 base buffer over a white background: the bottom pixel is a volume pixel whose
        // RGB is already composited (alpha a'² + 1 − a' of the blend, here 0.75), the top one
        // is the bare background (alpha 1). Neither gets the background added again.
        let px = [0.5, 0.0, 0.0, 0.75, 1.0, 1.0, 1.0, 1.0];
        let out = base_to_rgba8(&px, 1, 2);
        // Top row first.
        assert_eq!(&out[0..4], &[255, 255, 255, 255]);
        assert_eq!(&out[4..8], &[128, 0, 0, 255]);
        assert_eq!(flip_rows_rgba8(&out, 1, 2)[0..4], out[4..8]);
    }
}
