//! The silhouette overlay: a one-pixel line on the near side of every boundary between an object
//! and the background or another object, found from the item and depth buffers after shading.
//! (The wireframe overlay is drawn by the shader itself, from each pixel's distance to its
//! triangle's edges.)

use super::color::encode_srgb8;
use super::color::Rgba;

/// Draws the silhouette of `items` (item index per pixel, `u32::MAX` for background) into `rgba`,
/// using `depth` (eye depth) to put the line on the nearer side.
pub fn silhouette(items: &[u32], depth: &[f32], width: u32, height: u32, color: Rgba, rgba: &mut [u8]) {
    let (w, h) = (width as usize, height as usize);
    let ink = [encode_srgb8(color[0]), encode_srgb8(color[1]), encode_srgb8(color[2]), 255];
    let mut marks = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let it = items[i];
            if it == u32::MAX {
                continue;
            }
            let mut edge = false;
            let neighbours = [
                (x > 0).then(|| i - 1),
                (x + 1 < w).then(|| i + 1),
                (y > 0).then(|| i - w),
                (y + 1 < h).then(|| i + w),
            ];
            for j in neighbours.into_iter().flatten() {
                let other = items[j];
                if other == u32::MAX || (other != it && depth[j] > depth[i]) {
                    edge = true;
                    break;
                }
            }
            if edge {
                marks.push(i);
            }
        }
    }
    for i in marks {
        if let Some(px) = rgba.get_mut(i * 4..i * 4 + 4) {
            px.copy_from_slice(&ink);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silhouette_marks_object_pixels_next_to_background() {
        // 4x3 image: item 0 in the middle two columns.
        let m = u32::MAX;
        let items = [m, 0, 0, m, m, 0, 0, m, m, 0, 0, m];
        let depth = [1.0; 12];
        let mut rgba = vec![0u8; 48];
        silhouette(&items, &depth, 4, 3, [1.0; 4], &mut rgba);
        let marked: Vec<bool> = rgba.chunks(4).map(|p| p[0] == 255).collect();
        assert_eq!(marked, [false, true, true, false, false, true, true, false, false, true, true, false]);
    }

    #[test]
    fn silhouette_puts_line_on_the_nearer_object() {
        let items = [0, 0, 1, 1];
        let depth = [1.0, 1.0, 2.0, 2.0];
        let mut rgba = vec![0u8; 16];
        silhouette(&items, &depth, 4, 1, [1.0; 4], &mut rgba);
        let marked: Vec<bool> = rgba.chunks(4).map(|p| p[0] == 255).collect();
        assert_eq!(marked, [false, true, false, false]);
    }
}
