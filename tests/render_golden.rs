//! Golden image: a small fixed scene compared per pixel with `fixtures/golden/`.
//! Regenerate with `LATHE_BLESS=1 cargo test --test render_golden` after an intended change,
//! and look at the new image before committing it.

use std::path::PathBuf;

use glam::{DMat4, DVec3};
use lathe::render::{self, Frame, RenderItem, Settings};
use lathe::scene::{Camera, Light};

mod render_support;
use render_support::{colored, cuboid, sphere};

/// Channel difference still counted as equal (rounding of shading on another platform).
const CHANNEL_TOLERANCE: i32 = 3;
/// Fraction of pixels allowed beyond the tolerance (edge pixels whose coverage flips).
const OUTLIER_FRACTION: f64 = 0.002;

fn golden_scene() -> Frame {
    let ball = colored(sphere(DVec3::new(0.0, 1.2, 0.0), 0.7, 16, 8), 1, [0.8, 0.15, 0.1]);
    let block = colored(cuboid(DVec3::new(-0.8, 0.0, -0.8), DVec3::new(0.8, 0.5, 0.8)), 2, [0.2, 0.35, 0.7]);
    let post = colored(cuboid(DVec3::new(-0.15, 0.0, -0.15), DVec3::new(0.15, 1.4, 0.15)), 3, [0.85, 0.8, 0.3]);
    let items = [
        RenderItem::new(&ball).unwrap(),
        RenderItem::new(&block).unwrap(),
        RenderItem::new(&post).unwrap().with_transform(DMat4::from_translation(DVec3::new(1.4, 0.0, 0.6))),
    ];
    let camera = Camera::perspective("golden", DVec3::new(3.2, 2.6, 4.0), DVec3::new(0.2, 0.6, 0.0), 42.0);
    let light = Light::directional(DVec3::new(0.8, -1.0, -0.5));
    render::render(&items, &camera, &light, &Settings::sized(320, 240)).unwrap()
}

#[test]
fn golden_sphere_and_boxes_with_shadows() {
    check_golden(&golden_scene(), "sphere_boxes_320x240");
}

/// The embedded demo scene (goblet, pawn, clipped difference) through scene evaluation, the
/// kernel and the renderer's default framing camera.
#[test]
fn golden_demo_scene() {
    let scene = lathe::scene::demo_scene().unwrap();
    let evaluation = lathe::scene::Evaluator::new().evaluate(&scene, std::path::Path::new(".")).unwrap();
    let frame = render::render_scene(&scene, &evaluation, None, &Settings::sized(320, 180)).unwrap();
    check_golden(&frame, "demo_320x180");
}

/// Compares `frame` with `fixtures/golden/NAME.png` per pixel (`LATHE_BLESS=1` rewrites it); a
/// failure leaves the actual image beside the golden one.
fn check_golden(frame: &Frame, name: &str) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("fixtures/golden/{name}.png"));
    if std::env::var_os("LATHE_BLESS").is_some_and(|v| v == "1") {
        frame.write_png(&path).unwrap();
        return;
    }
    let bytes = std::fs::read(&path).unwrap_or_else(|e| {
        panic!("golden image {} missing ({e}); run with LATHE_BLESS=1 to create it", path.display())
    });
    let golden = Frame::decode_png(&bytes).unwrap();
    assert_eq!((golden.width, golden.height), (frame.width, frame.height), "golden image size");
    let (mut outliers, mut worst) = (0usize, 0i32);
    for (a, b) in frame.rgba.chunks(4).zip(golden.rgba.chunks(4)) {
        let d = (0..4).map(|k| (a[k] as i32 - b[k] as i32).abs()).max().unwrap_or(0);
        worst = worst.max(d);
        if d > CHANNEL_TOLERANCE {
            outliers += 1;
        }
    }
    let allowed = (OUTLIER_FRACTION * (frame.width * frame.height) as f64) as usize;
    if outliers > allowed {
        let failed = path.with_file_name(format!("{name}.actual.png"));
        let _ = frame.write_png(&failed);
        panic!("{outliers} pixels differ by more than {CHANNEL_TOLERANCE} (allowed {allowed}, worst {worst}); actual image in {}", failed.display());
    }
}
