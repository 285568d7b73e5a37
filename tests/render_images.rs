//! Image checks of the renderer that can fail for real: coverage against exact projections,
//! occlusion, shadows, camera maths, shading modes, the fill rule and near-plane clipping.

use glam::{DMat4, DVec3};
use lathe::render::{self, Frame, Overlay, RenderItem, Settings, Shading};
use lathe::scene::{Camera, Light, Projection};
use lathe::{Mesh, SourceTag};

mod render_support;
use render_support::{colored, cuboid, sphere};

fn item(m: &Mesh) -> RenderItem {
    RenderItem::new(m).expect("valid test mesh")
}

fn plain(w: u32, h: u32) -> Settings {
    Settings { shadows: false, ground_plane: false, specular: 0.0, ..Settings::sized(w, h) }
}

/// Pixel (x, y) of world point `p` under `camera` with the given clip range, and its eye depth.
fn project(camera: &Camera, p: DVec3, w: u32, h: u32, near: f64, far: f64) -> (f64, f64, f64) {
    let m = camera.projection_matrix(w as f64 / h as f64, near, far) * camera.view_matrix();
    let c = m.project_point3(p);
    let d = -camera.view_matrix().transform_point3(p).z;
    ((c.x * 0.5 + 0.5) * w as f64, (0.5 - c.y * 0.5) * h as f64, d)
}

fn px(f: &Frame, x: f64, y: f64) -> [u8; 4] {
    f.pixel(x as u32, y as u32).expect("pixel inside the image")
}

fn luma(p: [u8; 4]) -> f64 {
    (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0
}

fn covered(f: &Frame) -> usize {
    f.depth.iter().filter(|d| d.is_finite()).count()
}

#[test]
fn sphere_silhouette_matches_projected_disc_area() {
    let (w, h) = (480u32, 360u32);
    let fov = 40.0f64;
    let sph = item(&sphere(DVec3::ZERO, 1.0, 384, 192));
    let s = plain(w, h);
    let scale = (h as f64 / 2.0) / (fov.to_radians() / 2.0).tan();
    // On the axis, and 12 degrees off it (an ellipse).
    for (dist, theta) in [(4.0f64, 0.0f64), (5.0, 12.0f64.to_radians())] {
        let dir = DVec3::new(theta.sin(), 0.0, -theta.cos());
        let cam = Camera::perspective("c", -dir * dist, -dir * dist + DVec3::NEG_Z, fov);
        let frame = render::render(std::slice::from_ref(&sph), &cam, &Light::ambient(1.0), &s).unwrap();
        let alpha = (1.0 / dist).asin();
        let denom = theta.cos().powi(2) - alpha.sin().powi(2);
        let a = alpha.sin() * alpha.cos() / denom;
        let b = alpha.sin() / denom.sqrt();
        let expected = std::f64::consts::PI * a * b * scale * scale;
        let got = covered(&frame) as f64;
        let err = (got - expected).abs() / expected;
        assert!(err < 0.01, "theta {theta}: {got} pixels, expected {expected:.1} (error {:.3}%)", err * 100.0);
    }
}

#[test]
fn nearer_body_occludes_farther_one_in_any_order() {
    let (w, h) = (200u32, 150u32);
    let near = item(&colored(cuboid(DVec3::new(-0.5, -0.5, 0.5), DVec3::new(0.5, 0.5, 1.5)), 1, [0.9, 0.1, 0.1]));
    let far = item(&colored(cuboid(DVec3::new(-1.5, -1.0, -2.5), DVec3::new(1.5, 1.0, -1.5)), 2, [0.1, 0.1, 0.9]));
    let cam = Camera::perspective("c", DVec3::new(0.0, 0.0, 6.0), DVec3::ZERO, 45.0);
    let light = Light::ambient(1.0);
    let a = render::render(&[near.clone(), far.clone()], &cam, &light, &plain(w, h)).unwrap();
    let b = render::render(&[far, near], &cam, &light, &plain(w, h)).unwrap();
    assert_eq!(a.rgba, b.rgba, "submission order changed the image");
    let (cx, cy, _) = project(&cam, DVec3::new(0.0, 0.0, 1.5), w, h, 1.0, 10.0);
    let centre = px(&a, cx, cy);
    assert!(centre[0] > 200 && centre[2] < 100, "centre should be the red box: {centre:?}");
    let d = a.depth_at(cx as u32, cy as u32).unwrap();
    assert!((d - 4.5).abs() < 0.01, "depth of the near face {d}");
    let (sx, sy, _) = project(&cam, DVec3::new(1.2, 0.0, -1.5), w, h, 1.0, 10.0);
    let side = px(&a, sx, sy);
    assert!(side[2] > 200 && side[0] < 100, "beside it the blue box: {side:?}");
    let d = a.depth_at(sx as u32, sy as u32).unwrap();
    assert!((d - 7.5).abs() < 0.01, "depth of the far face {d}");
}

/// A unit box on the ground lit along `dir`, seen from the front and above.
fn shadow_scene(dir: DVec3) -> (Vec<RenderItem>, Camera, Light, Settings) {
    let b = item(&cuboid(DVec3::ZERO, DVec3::ONE));
    let cam = Camera::perspective("c", DVec3::new(0.5, 5.0, 6.0), DVec3::new(0.5, 0.0, 0.5), 50.0);
    let mut light = Light::directional(dir);
    light.ambient_intensity = 0.15;
    let s = Settings { specular: 0.0, ..Settings::sized(320, 240) };
    (vec![b], cam, light, s)
}

#[test]
fn ground_in_shadow_is_darker_and_shadow_follows_light() {
    let (items, cam, light, s) = shadow_scene(DVec3::new(1.0, -1.0, 0.0));
    let f = render::render(&items, &cam, &light, &s).unwrap();
    let at = |f: &Frame, p: DVec3| {
        let (x, y, _) = project(&cam, p, 320, 240, 1.0, 20.0);
        luma(px(f, x, y))
    };
    let east = DVec3::new(1.5, 0.0, 0.5);
    let west = DVec3::new(-0.5, 0.0, 0.5);
    let open = DVec3::new(0.5, 0.0, 2.0);
    assert!(at(&f, east) + 40.0 < at(&f, open), "east {} open {}", at(&f, east), at(&f, open));
    assert!((at(&f, west) - at(&f, open)).abs() < 3.0, "west lit: {} vs {}", at(&f, west), at(&f, open));
    let (items2, _, light2, _) = shadow_scene(DVec3::new(-1.0, -1.0, 0.0));
    let g = render::render(&items2, &cam, &light2, &s).unwrap();
    assert!(at(&g, west) + 40.0 < at(&g, open), "moved shadow: west {} open {}", at(&g, west), at(&g, open));
    assert!((at(&g, east) - at(&g, open)).abs() < 3.0, "east now lit: {} vs {}", at(&g, east), at(&g, open));
    let mut no_shadow = s.clone();
    no_shadow.shadows = false;
    let n = render::render(&items, &cam, &light, &no_shadow).unwrap();
    assert!((at(&n, east) - at(&n, open)).abs() < 3.0, "without shadows the ground is uniform");
}

#[test]
fn lit_flat_faces_have_no_shadow_acne() {
    // Light from above and slightly aside: the box top and the open ground face it.
    let (items, cam, light, s) = shadow_scene(DVec3::new(0.3, -1.0, 0.2));
    let f = render::render(&items, &cam, &light, &s).unwrap();
    for (lo, hi) in [
        (DVec3::new(0.1, 1.0, 0.1), DVec3::new(0.9, 1.0, 0.9)),
        (DVec3::new(-1.5, 0.0, 1.5), DVec3::new(2.5, 0.0, 2.5)),
    ] {
        let mut values = Vec::new();
        for i in 0..=10 {
            for j in 0..=10 {
                let p = lo + (hi - lo) * DVec3::new(i as f64 / 10.0, 0.0, j as f64 / 10.0);
                let (x, y, _) = project(&cam, p, 320, 240, 1.0, 20.0);
                values.push(px(&f, x, y));
            }
        }
        let first = values[0];
        for v in &values {
            for k in 0..3 {
                assert!((v[k] as i32 - first[k] as i32).abs() <= 2, "acne on face {lo}..{hi}: {v:?} vs {first:?}");
            }
        }
        assert!(luma(first) > 100.0, "the face is lit: {first:?}");
    }
}

#[test]
fn switching_cameras_moves_points_where_camera_maths_says() {
    let (w, h) = (240u32, 180u32);
    let marker_at = DVec3::new(-0.2, 0.9, 0.8);
    let marker = item(&colored(cuboid(marker_at - 0.1, marker_at + 0.1), 1, [1.0, 0.0, 0.0]));
    let body = item(&colored(sphere(DVec3::new(-1.0, 0.0, 0.5), 0.6, 24, 12), 2, [0.5, 0.5, 0.5]));
    let mut persp = Camera::perspective("p", DVec3::new(3.0, 2.0, 4.0), DVec3::ZERO, 35.0);
    persp.near = Some(0.5);
    persp.far = Some(20.0);
    let mut ortho = Camera::orthographic("o", DVec3::new(0.0, 6.0, 0.0), DVec3::ZERO, 4.0);
    ortho.up = DVec3::NEG_Z;
    ortho.near = Some(0.5);
    ortho.far = Some(20.0);
    let items = [marker, body];
    let mut hits = Vec::new();
    for cam in [&persp, &ortho] {
        let f = render::render(&items, cam, &Light::ambient(1.0), &plain(w, h)).unwrap();
        let (x, y, d) = project(cam, marker_at, w, h, 0.5, 20.0);
        let p = px(&f, x, y);
        assert!(p[0] > 200 && p[1] < 40, "{}: marker expected at ({x:.1}, {y:.1}), found {p:?}", cam.name);
        let depth = f.depth_at(x as u32, y as u32).unwrap() as f64;
        assert!(depth <= d && depth >= d - 0.18, "{}: depth {depth} vs centre depth {d}", cam.name);
        hits.push(((x, y), f));
    }
    // Each camera's marker pixel is elsewhere in the other view.
    let ((x0, y0), _) = &hits[0];
    let ((x1, y1), f1) = &hits[1];
    assert!((x0 - x1).abs() + (y0 - y1).abs() > 20.0);
    assert!(px(f1, *x0, *y0)[1] > 30 || px(f1, *x0, *y0)[0] < 200, "views should differ");
}

#[test]
fn gouraud_and_flat_differ_on_curves_and_agree_on_flat_faces() {
    let (w, h) = (200u32, 200u32);
    let cam = Camera::perspective("c", DVec3::new(0.0, 0.0, 5.0), DVec3::ZERO, 40.0);
    let mut light = Light::directional(DVec3::new(-0.3, -0.5, -1.0));
    light.intensity = 0.8;
    let shade = |items: &[RenderItem], shading: Shading| {
        let s = Settings { shading, ..plain(w, h) };
        render::render(items, &cam, &light, &s).unwrap()
    };
    let ball = [item(&sphere(DVec3::ZERO, 1.5, 16, 8))];
    let (g, fl, ph) = (shade(&ball, Shading::Gouraud), shade(&ball, Shading::Flat), shade(&ball, Shading::Phong));
    let mean_diff = |a: &Frame, b: &Frame| {
        let (mut sum, mut n) = (0.0, 0);
        for i in 0..a.depth.len() {
            if a.depth[i].is_finite() {
                sum += (0..3).map(|k| (a.rgba[i * 4 + k] as f64 - b.rgba[i * 4 + k] as f64).abs()).sum::<f64>() / 3.0;
                n += 1;
            }
        }
        sum / n as f64
    };
    assert!(mean_diff(&g, &fl) > 3.0, "Gouraud and flat look alike on a coarse sphere: {}", mean_diff(&g, &fl));
    assert!(mean_diff(&g, &ph) < mean_diff(&g, &fl), "Phong should be closer to Gouraud than flat is");
    // Flat faces: a box turned towards the camera; every face pixel agrees.
    let turned = DMat4::from_rotation_y(0.5) * DMat4::from_rotation_x(0.4);
    let b = [item(&cuboid(DVec3::splat(-1.0), DVec3::splat(1.0))).with_transform(turned)];
    let (g, fl) = (shade(&b, Shading::Gouraud), shade(&b, Shading::Flat));
    let mut compared = 0;
    for i in 0..g.depth.len() {
        if g.depth[i].is_finite() {
            for k in 0..3 {
                assert!((g.rgba[i * 4 + k] as i32 - fl.rgba[i * 4 + k] as i32).abs() <= 1, "pixel {i}");
            }
            compared += 1;
        }
    }
    assert!(compared > 5000, "box covers {compared} pixels");
}

#[test]
fn shared_edges_cover_every_pixel_exactly_once() {
    // An orthographic camera mapping world (x, y) to pixel (x, h − y): a jittered triangulated
    // grid whose outer boundary runs through pixel centres (x 10.5..50.5, y 8.5..40.5).
    let (w, h) = (64u32, 48u32);
    let (nx, ny) = (8usize, 8usize);
    let mut seed = 12345u64;
    let mut jitter = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 33) % 401) as f64 / 256.0 - 200.0 / 256.0
    };
    let mut pos = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let mut x = 10.5 + 5.0 * i as f64;
            let mut y = 8.5 + 4.0 * j as f64;
            if i > 0 && i < nx && j > 0 && j < ny {
                // Half the inner vertices stay on pixel centres, the rest move by 1/256 steps.
                if (i + j) % 2 == 0 {
                    x += jitter();
                    y += jitter();
                }
            }
            pos.push(DVec3::new(x, h as f64 - y, 0.0));
        }
    }
    let v = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut tris = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            let pair = if (i + j) % 2 == 0 { [[a, b, c], [a, c, d]] } else { [[a, b, d], [b, c, d]] };
            for mut t in pair {
                let n = (pos[t[1] as usize] - pos[t[0] as usize]).cross(pos[t[2] as usize] - pos[t[0] as usize]);
                if n.z < 0.0 {
                    t.swap(1, 2);
                }
                tris.push(t);
            }
        }
    }
    let grid = item(&Mesh::from_triangles(pos, tris, SourceTag(0)));
    let centre = DVec3::new(w as f64 / 2.0, h as f64 / 2.0, 0.0);
    let cam = Camera::orthographic("o", centre + DVec3::Z * 10.0, centre, h as f64);
    let counts = render::overdraw(&[grid], &cam, &plain(w, h)).unwrap();
    for y in 0..h {
        for x in 0..w {
            let inside = (10..50).contains(&x) && (8..40).contains(&y);
            let n = counts[(y * w + x) as usize];
            assert_eq!(n, u32::from(inside), "pixel ({x}, {y}) drawn {n} times");
        }
    }
}

#[test]
fn triangles_crossing_the_near_plane_render_without_artefacts() {
    // An eye 1 above a floor that runs far behind and in front of it, looking level.
    let (w, h) = (160u32, 120u32);
    let fov = 60.0f64;
    let floor = Mesh::from_triangles(
        vec![
            DVec3::new(-100.0, 0.0, 50.0),
            DVec3::new(100.0, 0.0, 50.0),
            DVec3::new(100.0, 0.0, -50.0),
            DVec3::new(-100.0, 0.0, -50.0),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
        SourceTag(0),
    );
    let mut cam = Camera::perspective("c", DVec3::new(0.0, 1.0, 0.0), DVec3::new(0.0, 1.0, -10.0), fov);
    cam.near = Some(0.05);
    cam.far = Some(200.0);
    for overlay in [Overlay::None, Overlay::Wireframe] {
        let s = Settings { overlay, ..plain(w, h) };
        let f = render::render(&[item(&floor)], &cam, &Light::ambient(1.0), &s).unwrap();
        let t = (fov.to_radians() / 2.0).tan();
        for y in 0..h {
            let ndc_y = 1.0 - 2.0 * (y as f64 + 0.5) / h as f64;
            let expected = if ndc_y < 0.0 { 1.0 / (-ndc_y * t) } else { f64::INFINITY };
            for x in [0, w / 3, w / 2, w - 1] {
                let d = f.depth_at(x, y).unwrap() as f64;
                if expected > 45.0 {
                    // Towards the horizon the floor ends at z = −50; only check it is not nearer.
                    assert!(d > 40.0, "row {y}: depth {d}");
                } else {
                    assert!((d - expected).abs() / expected < 1e-3, "row {y} col {x}: depth {d}, expected {expected}");
                }
            }
        }
        // The clipping seam is not drawn as a wireframe line: the bottom row is plain floor.
        let bottom: Vec<[u8; 4]> = (0..w).map(|x| f.pixel(x, h - 1).unwrap()).collect();
        assert!(bottom.iter().all(|p| *p == bottom[0]), "{overlay:?}: bottom row not uniform");
    }
}

#[test]
fn renders_are_deterministic_and_bad_input_is_an_error() {
    let items = [
        item(&sphere(DVec3::new(0.0, 1.0, 0.0), 1.0, 32, 16)),
        item(&cuboid(DVec3::new(1.0, 0.0, 0.0), DVec3::new(2.0, 1.5, 1.0))),
    ];
    let cam = Camera::perspective("c", DVec3::new(3.0, 3.0, 5.0), DVec3::new(0.5, 0.5, 0.0), 45.0);
    let s = Settings { overlay: Overlay::Silhouette, ..Settings::sized(160, 120) };
    let a = render::render(&items, &cam, &Light::point(DVec3::new(2.0, 6.0, 3.0)), &s).unwrap();
    let b = render::render(&items, &cam, &Light::point(DVec3::new(2.0, 6.0, 3.0)), &s).unwrap();
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(a.depth, b.depth);
    let light = Light::default();
    assert!(render::render(&items, &cam, &light, &Settings::sized(0, 10)).is_err());
    assert!(render::render(&items, &cam, &light, &Settings::sized(100_000, 10)).is_err());
    let mut bad_cam = cam.clone();
    bad_cam.projection = Projection::Perspective { fov_y_deg: -5.0 };
    assert!(render::render(&items, &bad_cam, &light, &s).is_err());
    let singular = items[0].clone().with_transform(DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0)));
    assert!(render::render(&[singular], &cam, &light, &s).is_err());
    let empty = render::render(&[], &cam, &light, &s).unwrap();
    assert_eq!(covered(&empty), 0);
}

#[test]
fn mirrored_items_are_drawn_and_cast_shadows() {
    let (w, h) = (160u32, 120u32);
    let cam = Camera::perspective("c", DVec3::new(1.0, 3.0, 5.0), DVec3::new(0.0, 0.5, 0.0), 45.0);
    let light = Light::directional(DVec3::new(1.0, -1.0, 0.0));
    let s = Settings { specular: 0.0, ..Settings::sized(w, h) };
    let body = cuboid(DVec3::new(-0.5, 0.0, -0.5), DVec3::new(0.5, 1.0, 0.5));
    let plain_img = render::render(&[item(&body)], &cam, &light, &s).unwrap();
    let mirror = item(&body).with_transform(DMat4::from_scale(DVec3::new(-1.0, 1.0, 1.0)));
    let mirrored = render::render(&[mirror], &cam, &light, &s).unwrap();
    // The box is symmetric in x, so mirroring it must not change the picture.
    let differing = plain_img.rgba.chunks(4).zip(mirrored.rgba.chunks(4)).filter(|(a, b)| a != b).count();
    assert!(differing < 20, "{differing} pixels differ");
}

#[test]
fn point_lights_cast_shadows_from_outside_and_inside_the_scene() {
    let (w, h) = (320u32, 240u32);
    let s = Settings { specular: 0.0, ..Settings::sized(w, h) };
    let luma_at = |f: &Frame, cam: &Camera, p: DVec3| {
        let (x, y, _) = project(cam, p, w, h, 1.0, 20.0);
        luma(px(f, x, y))
    };
    // Above a box: one perspective map.
    let cam = Camera::perspective("c", DVec3::new(0.5, 5.0, 6.0), DVec3::new(0.5, 0.0, 0.5), 50.0);
    let light = Light::point(DVec3::new(0.5, 3.0, 0.5));
    let f = render::render(&[item(&cuboid(DVec3::ZERO, DVec3::ONE))], &cam, &light, &s).unwrap();
    let (dark, bright) = (luma_at(&f, &cam, DVec3::new(1.2, 0.0, 0.5)), luma_at(&f, &cam, DVec3::new(1.6, 0.0, 0.5)));
    assert!(dark + 25.0 < bright, "spot map: shadow {dark} vs lit {bright}");
    // Between two boxes: the light is inside the casters' bounds, so a cube map.
    let cam = Camera::perspective("c", DVec3::new(2.5, 6.0, 8.0), DVec3::new(2.5, 0.0, 0.5), 60.0);
    let light = Light::point(DVec3::new(2.5, 1.5, 0.5));
    let boxes =
        [item(&cuboid(DVec3::ZERO, DVec3::ONE)), item(&cuboid(DVec3::new(4.0, 0.0, 0.0), DVec3::new(5.0, 1.0, 1.0)))];
    let f = render::render(&boxes, &cam, &light, &s).unwrap();
    for (shadowed, lit) in [
        (DVec3::new(-0.5, 0.0, 0.5), DVec3::new(-0.5, 0.0, 2.5)),
        (DVec3::new(5.5, 0.0, 0.5), DVec3::new(5.5, 0.0, 2.5)),
    ] {
        let (dark, bright) = (luma_at(&f, &cam, shadowed), luma_at(&f, &cam, lit));
        assert!(dark + 25.0 < bright, "cube map: shadow at {shadowed} {dark} vs lit at {lit} {bright}");
    }
}

#[test]
fn images_do_not_depend_on_the_thread_count() {
    let items = [
        item(&sphere(DVec3::new(0.0, 1.0, 0.0), 1.0, 48, 24)),
        item(&cuboid(DVec3::new(1.0, 0.0, 0.0), DVec3::new(2.0, 1.5, 1.0))),
    ];
    let cam = Camera::perspective("c", DVec3::new(3.0, 3.0, 5.0), DVec3::new(0.5, 0.5, 0.0), 45.0);
    let s = Settings { overlay: Overlay::Wireframe, ..Settings::sized(200, 150) };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| render::render(&items, &cam, &Light::default(), &s).unwrap())
    };
    let (one, three) = (run(1), run(3));
    assert_eq!(one.rgba, three.rgba);
    assert_eq!(one.depth, three.depth);
}

#[test]
fn inconsistent_prepared_mesh_is_an_error() {
    let mut m = render::RenderMesh::new(&cuboid(DVec3::ZERO, DVec3::ONE)).unwrap();
    m.normals.pop();
    let bad = RenderItem::prepared(std::sync::Arc::new(m));
    let cam = Camera::default();
    let r = render::render(&[bad], &cam, &Light::default(), &Settings::sized(32, 32));
    assert!(matches!(r, Err(render::RenderError::InconsistentMesh { item: 0, .. })), "{r:?}");
}

#[test]
fn overlays_draw_edges_and_outlines_but_not_on_the_ground() {
    let (w, h) = (160u32, 120u32);
    let cam = Camera::perspective("c", DVec3::new(0.0, 1.5, 5.0), DVec3::new(0.0, 0.5, 0.0), 40.0);
    let body = [item(&cuboid(DVec3::new(-0.5, 0.0, -0.5), DVec3::new(0.5, 1.0, 0.5)))];
    let ink = [0.0, 1.0, 0.0, 1.0];
    let run = |overlay: Overlay| {
        let s = Settings { overlay, overlay_color: ink, shadows: false, ..Settings::sized(w, h) };
        render::render(&body, &cam, &Light::default(), &s).unwrap()
    };
    let is_ink = |p: [u8; 4]| p[1] == 255 && p[0] == 0 && p[2] == 0;
    let count = |f: &Frame| f.rgba.chunks(4).filter(|p| is_ink([p[0], p[1], p[2], p[3]])).count();
    let (plain_img, wire, outline) = (run(Overlay::None), run(Overlay::Wireframe), run(Overlay::Silhouette));
    assert_eq!(count(&plain_img), 0);
    // The front face's diagonal runs through its centre: the wireframe draws there.
    let (cx, cy, _) = project(&cam, DVec3::new(0.0, 0.5, 0.5), w, h, 1.0, 20.0);
    assert!((-1..=1).any(|d| is_ink(px(&wire, cx + d as f64, cy))), "no wire at the face diagonal");
    // The silhouette leaves the face interior alone but outlines the box against the ground.
    assert!(!is_ink(px(&outline, cx, cy)));
    let (lx, ly, _) = project(&cam, DVec3::new(-0.5, 0.5, 0.5), w, h, 1.0, 20.0);
    assert!((-2..=2).any(|d| is_ink(px(&outline, lx + d as f64, ly))), "no outline at the left edge");
    // Neither overlay draws on the ground plane far from the box.
    let (gx, gy, _) = project(&cam, DVec3::new(1.7, 0.0, 1.3), w, h, 1.0, 20.0);
    for f in [&wire, &outline] {
        for dx in -3..=3 {
            for dy in -3..=3 {
                assert!(!is_ink(px(f, gx + dx as f64, gy + dy as f64)), "ink on the ground");
            }
        }
    }
    assert!(count(&wire) > count(&outline) / 2 && count(&outline) > 100);
}

#[test]
fn reused_renderer_gives_the_same_frames_as_fresh_ones() {
    let big = [item(&sphere(DVec3::ZERO, 1.0, 64, 32)), item(&cuboid(DVec3::splat(1.2), DVec3::splat(2.0)))];
    let small = [item(&cuboid(DVec3::splat(-0.5), DVec3::splat(0.5)))];
    let cam = Camera::perspective("c", DVec3::new(2.0, 3.0, 6.0), DVec3::ZERO, 45.0);
    let light = Light::default();
    let mut renderer = render::Renderer::new();
    for (items, size) in [(&big[..], (200, 150)), (&small[..], (120, 90)), (&big[..], (64, 48))] {
        let s = Settings::sized(size.0, size.1);
        let reused = renderer.render(items, &cam, &light, &s).unwrap();
        let fresh = render::render(items, &cam, &light, &s).unwrap();
        assert_eq!(reused.rgba, fresh.rgba);
        assert_eq!(reused.depth, fresh.depth);
    }
}

#[test]
fn recycled_frames_are_overwritten_everywhere() {
    // Each frame is drawn into the previous one's buffers, from a different scene and size, so
    // any pixel the renderer failed to write would keep the old image and differ from a fresh one.
    let big = [item(&sphere(DVec3::ZERO, 1.0, 64, 32)), item(&cuboid(DVec3::splat(1.2), DVec3::splat(2.0)))];
    let small = [item(&cuboid(DVec3::splat(-0.5), DVec3::splat(0.5)))];
    let cam = Camera::perspective("c", DVec3::new(2.0, 3.0, 6.0), DVec3::ZERO, 45.0);
    let light = Light::default();
    let mut renderer = render::Renderer::new();
    let runs = [(&big[..], (160, 120), true), (&small[..], (160, 120), false), (&big[..], (64, 48), true)];
    for (items, size, ground) in runs {
        let s = Settings { ground_plane: ground, ..Settings::sized(size.0, size.1) };
        let reused = renderer.render(items, &cam, &light, &s).unwrap();
        let fresh = render::render(items, &cam, &light, &s).unwrap();
        assert_eq!(reused.rgba, fresh.rgba);
        assert_eq!(reused.depth, fresh.depth);
        renderer.recycle(reused);
    }
}

#[test]
fn reused_shadow_map_follows_moved_casters_and_lights() {
    let ball = std::sync::Arc::new(render::RenderMesh::new(&sphere(DVec3::ZERO, 0.6, 32, 16)).unwrap());
    let at =
        |x: f64| RenderItem::prepared(ball.clone()).with_transform(DMat4::from_translation(DVec3::new(x, 0.8, 0.0)));
    let cam = Camera::perspective("c", DVec3::new(0.0, 4.0, 6.0), DVec3::ZERO, 45.0);
    let left = Light::directional(DVec3::new(0.6, -1.0, -0.2));
    let right = Light::directional(DVec3::new(-0.6, -1.0, -0.2));
    let other_cam = Camera::perspective("d", DVec3::new(3.0, 3.0, 5.0), DVec3::ZERO, 40.0);
    let s = Settings::sized(160, 120);
    let mut renderer = render::Renderer::new();
    // Same scene twice (cache hit), then a moved caster, a moved light, a moved camera, and back.
    let steps = [
        (at(-0.5), &left, &cam),
        (at(-0.5), &left, &cam),
        (at(0.7), &left, &cam),
        (at(0.7), &right, &cam),
        (at(0.7), &right, &other_cam),
        (at(-0.5), &left, &cam),
    ];
    let mut frames = Vec::new();
    for (item, light, camera) in steps {
        let items = [item];
        let reused = renderer.render(&items, camera, light, &s).unwrap();
        let fresh = render::render(&items, camera, light, &s).unwrap();
        assert!(reused.rgba == fresh.rgba, "reused shadow map differs from a fresh one");
        frames.push(reused.rgba);
    }
    assert!(frames[2] != frames[1] && frames[3] != frames[2], "the scene changes must show");
}
