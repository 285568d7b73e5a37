//! A shadow map prepared ahead of a frame ([`PreparedShadow`]) replaces the frame's own depth pass
//! from the light exactly: the image is the same, and the renderer counts no build of its own.

use glam::DVec3;
use lathe::render::{PreparedShadow, RenderItem, Renderer, Settings};
use lathe::scene::{Camera, Light};

mod render_support;
use render_support::{cuboid, sphere};

fn items() -> Vec<RenderItem> {
    let ball = sphere(DVec3::new(0.0, 1.0, 0.0), 0.6, 48, 24);
    let slab = cuboid(DVec3::new(-1.5, -0.2, -1.5), DVec3::new(1.5, 0.0, 1.5));
    vec![RenderItem::new(&ball).unwrap(), RenderItem::new(&slab).unwrap()]
}

#[test]
fn an_adopted_shadow_gives_the_same_frame_without_a_build_of_its_own() {
    let items = items();
    let camera = Camera::default();
    let settings = Settings::sized(160, 120);
    for light in [Light::default(), Light::point(DVec3::new(1.0, 4.0, 2.0)), Light::point(DVec3::new(0.0, 1.0, 0.0))] {
        let mut own = Renderer::new();
        let reference = own.render(&items, &camera, &light, &settings).unwrap();
        assert_eq!(own.shadow_builds(), 1);
        let mut adopted = Renderer::new();
        adopted.adopt_shadow(PreparedShadow::build(&items, &light, &settings));
        let frame = adopted.render(&items, &camera, &light, &settings).unwrap();
        assert_eq!(adopted.shadow_builds(), 0, "the adopted map was rebuilt for {light:?}");
        assert!(frame.rgba == reference.rgba, "the adopted map shades differently for {light:?}");
        // Another light no longer matches it: that frame builds its own.
        let other = Light::directional(DVec3::new(0.3, -1.0, 0.1));
        adopted.render(&items, &camera, &other, &settings).unwrap();
        assert_eq!(adopted.shadow_builds(), 1);
    }
}

#[test]
fn a_shadow_prepared_for_other_meshes_is_not_used() {
    let items = items();
    let light = Light::default();
    let settings = Settings::sized(96, 64);
    let mut r = Renderer::new();
    // Same shapes, but other (re-prepared) meshes: identity of the meshes decides, not equality.
    r.adopt_shadow(PreparedShadow::build(&self::items(), &light, &settings));
    r.render(&items, &Camera::default(), &light, &settings).unwrap();
    assert_eq!(r.shadow_builds(), 1);
}
