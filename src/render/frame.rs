//! The rendered image: RGBA8 sRGB pixels, a depth per pixel, timings; PNG output.

use std::io::Write as _;
use std::path::Path;

use super::RenderError;

/// Wall-clock time of each stage of one frame, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RenderStats {
    /// Vertex transform, lighting at vertices, clipping, culling and triangle setup.
    pub geometry_ms: f64,
    /// The shadow-map depth pass from the light (zero without shadows).
    pub shadow_ms: f64,
    /// Binning and rasterizing the visible triangles into depth and triangle-id tiles (bands are
    /// rasterized and shaded in one pass; its wall time is split by the CPU time of each half).
    pub raster_ms: f64,
    /// Per-pixel shading (interpolation, shadow lookups, sRGB encoding) and overlays.
    pub shade_ms: f64,
    /// The whole call, including preparation of items and the above.
    pub frame_ms: f64,
    /// Triangles submitted (including the ground plane).
    pub triangles_in: usize,
    /// Triangles that reached the rasterizer after culling and clipping.
    pub triangles_drawn: usize,
}

/// A rendered image.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major pixels from the top-left, 4 bytes each: sRGB-encoded red, green, blue, and alpha.
    pub rgba: Vec<u8>,
    /// Per pixel, the distance along the camera's view axis to the visible surface;
    /// `f32::INFINITY` where only background is seen.
    pub depth: Vec<f32>,
    /// How long the frame took.
    pub stats: RenderStats,
}

impl Frame {
    /// The RGBA bytes of pixel (`x`, `y`), or `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        let i = self.index(x, y)?;
        let p = self.rgba.get(i * 4..i * 4 + 4)?;
        Some([p[0], p[1], p[2], p[3]])
    }

    /// The depth at pixel (`x`, `y`), or `None` outside the image.
    pub fn depth_at(&self, x: u32, y: u32) -> Option<f32> {
        self.depth.get(self.index(x, y)?).copied()
    }

    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height).then(|| y as usize * self.width as usize + x as usize)
    }

    /// The image as a PNG file in memory (8-bit RGBA, sRGB chunk set).
    pub fn encode_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgba);
            enc.set_depth(png::BitDepth::Eight);
            enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
            let mut writer = enc.write_header().map_err(|e| RenderError::Png(e.to_string()))?;
            writer.write_image_data(&self.rgba).map_err(|e| RenderError::Png(e.to_string()))?;
            writer.finish().map_err(|e| RenderError::Png(e.to_string()))?;
        }
        Ok(out)
    }

    /// Writes the image as PNG to `path` atomically: into a temporary file beside it, then renamed,
    /// so a reader never sees half an image.
    pub fn write_png(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = self.encode_png()?;
        let io = |source| RenderError::Io { path: path.to_path_buf(), source };
        let file_name = path
            .file_name()
            .ok_or_else(|| io(std::io::Error::new(std::io::ErrorKind::InvalidInput, "the path has no file name")))?;
        let mut tmp_name = std::ffi::OsString::from(".");
        tmp_name.push(file_name);
        tmp_name.push(format!(".{}.tmp", std::process::id()));
        let tmp = path.with_file_name(tmp_name);
        let result = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(&bytes)?;
            f.sync_all()?;
            std::fs::rename(&tmp, path)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map_err(io)
    }

    /// Decodes an 8-bit RGBA or RGB PNG (as written by [`Frame::write_png`]) into a frame with no
    /// depth information (all depths infinite).
    pub fn decode_png(bytes: &[u8]) -> Result<Frame, RenderError> {
        let err = |e: png::DecodingError| RenderError::Png(e.to_string());
        let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        decoder.set_transformations(png::Transformations::EXPAND);
        let mut reader = decoder.read_info().map_err(err)?;
        let size =
            reader.output_buffer_size().ok_or_else(|| RenderError::Png("the image is too large to decode".into()))?;
        let mut buf = vec![0u8; size];
        let info = reader.next_frame(&mut buf).map_err(err)?;
        if info.bit_depth != png::BitDepth::Eight {
            return Err(RenderError::Png(format!("unsupported bit depth {:?}", info.bit_depth)));
        }
        let n = info.width as usize * info.height as usize;
        let rgba = match info.color_type {
            png::ColorType::Rgba => buf[..n * 4].to_vec(),
            png::ColorType::Rgb => buf[..n * 3].chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
            other => return Err(RenderError::Png(format!("unsupported colour type {other:?}"))),
        };
        Ok(Frame {
            width: info.width,
            height: info.height,
            rgba,
            depth: vec![f32::INFINITY; n],
            stats: RenderStats::default(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Frame {
        let (w, h) = (5u32, 3u32);
        let rgba = (0..w * h).flat_map(|i| [(i * 17) as u8, 255 - i as u8, 7, 255]).collect();
        Frame { width: w, height: h, rgba, depth: vec![1.0; 15], stats: RenderStats::default() }
    }

    #[test]
    fn frame_png_round_trips_pixels() {
        let f = checker();
        let back = Frame::decode_png(&f.encode_png().unwrap()).unwrap();
        assert_eq!((back.width, back.height), (5, 3));
        assert_eq!(back.rgba, f.rgba);
    }

    #[test]
    fn frame_write_png_replaces_file_atomically() {
        let dir = std::env::temp_dir().join(format!("lathe-frame-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("out.png");
        std::fs::write(&path, b"old").unwrap();
        checker().write_png(&path).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(Frame::decode_png(&bytes).unwrap().rgba, checker().rgba);
        let leftovers = std::fs::read_dir(&dir).unwrap().count();
        assert_eq!(leftovers, 1, "temporary file left behind");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn frame_write_png_reports_missing_directory() {
        let r = checker().write_png(Path::new("/nonexistent-lathe-dir/x.png"));
        assert!(matches!(r, Err(RenderError::Io { .. })));
    }

    #[test]
    fn frame_pixel_is_none_outside() {
        let f = checker();
        assert_eq!(f.pixel(4, 2), Some([238, 241, 7, 255]));
        assert_eq!(f.pixel(5, 0), None);
        assert_eq!(f.depth_at(0, 3), None);
    }
}
