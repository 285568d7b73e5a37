//! `lathe render SCENE -o OUT.png [--size WxH] [--camera NAME] [--shading gouraud|flat|phong]`.

use std::path::PathBuf;

use lathe::render::{render_scene, Overlay, Settings, Shading};

use super::{scene_input, CliError, CliResult};

/// Arguments of `lathe render`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scene file (JSON).
    pub scene: PathBuf,
    /// Output PNG.
    #[arg(short, long)]
    pub out: PathBuf,
    /// Image size as WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = parse_size)]
    pub size: (u32, u32),
    /// A camera of the scene by name (default: the scene's active camera, else a framing view).
    #[arg(long)]
    pub camera: Option<String>,
    /// Shading mode.
    #[arg(long, value_enum, default_value_t = ShadingArg::Gouraud)]
    pub shading: ShadingArg,
    /// Turn the shadow map off.
    #[arg(long)]
    pub no_shadows: bool,
    /// Leave out the ground plane.
    #[arg(long)]
    pub no_ground: bool,
    /// Draw silhouettes or the wireframe over the image.
    #[arg(long, value_enum, default_value_t = OverlayArg::None)]
    pub overlay: OverlayArg,
}

/// Shading modes on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum ShadingArg {
    /// Lighting at vertices, interpolated (the default).
    Gouraud,
    /// One colour per triangle.
    Flat,
    /// Lighting per pixel.
    Phong,
}

/// Overlays on the command line.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum OverlayArg {
    /// No lines.
    None,
    /// Object outlines.
    Silhouette,
    /// Triangle edges.
    Wireframe,
}

/// Parses `WIDTHxHEIGHT`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("'{s}' is not WIDTHxHEIGHT, e.g. 1280x720");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?))
}

/// The render settings these arguments ask for.
pub fn settings(args: &Args) -> Settings {
    let mut s = Settings::sized(args.size.0, args.size.1);
    s.shading = match args.shading {
        ShadingArg::Gouraud => Shading::Gouraud,
        ShadingArg::Flat => Shading::Flat,
        ShadingArg::Phong => Shading::Phong,
    };
    s.overlay = match args.overlay {
        OverlayArg::None => Overlay::None,
        OverlayArg::Silhouette => Overlay::Silhouette,
        OverlayArg::Wireframe => Overlay::Wireframe,
    };
    s.shadows = !args.no_shadows;
    s.ground_plane = !args.no_ground;
    s
}

/// Runs `lathe render`.
pub fn run(args: Args) -> CliResult {
    let e = scene_input::load(&args.scene)?;
    let settings = settings(&args);
    let frame = render_scene(&e.scene, &e.evaluation, args.camera.as_deref(), &settings)
        .map_err(|err| CliError::BadInput(format!("{}: {err}", args.scene.display())))?;
    frame.write_png(&args.out).map_err(|err| CliError::Internal(err.to_string()))?;
    let st = &frame.stats;
    println!(
        "wrote {} ({}x{}): evaluation {:.1} ms, frame {:.1} ms (shadow {:.1}, raster {:.1}, shade {:.1}), {} triangles",
        args.out.display(),
        frame.width,
        frame.height,
        e.eval_ms,
        st.frame_ms,
        st.shadow_ms,
        st.raster_ms,
        st.shade_ms,
        st.triangles_in
    );
    Ok(())
}
