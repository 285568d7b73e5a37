//! Picking benchmark: rays through a grid of pixels against about a million triangles, with the
//! per-run boxes of `PickIndex::pick` and with every triangle tested. Prints both times and their
//! ratio. Run: `cargo run -p lathe-ui --profile test --example pick_bench` (optimized, with the deps the
//! tests already built).

use std::path::Path;
use std::time::Instant;

use glam::{DVec2, DVec3};
use lathe::scene::{Body, Camera, Evaluator, Node, NodeKind, Segments, Transform};
use lathe::Scene;
use lathe_ui::pick::{ray_through, PickIndex};

fn main() {
    let mut scene = Scene::default();
    for i in 0..10 {
        let mut n =
            Node::new(&format!("ball {i}"), NodeKind::Body(Body::preset("sphere", Segments::new(2048).unwrap())));
        n.transform = Transform::translation((i % 5) as f64 * 1.2 - 2.4, (i / 5) as f64 * 1.2, 0.0);
        scene.nodes.push(n);
    }
    let e = match Evaluator::new().evaluate(&scene, Path::new(".")) {
        Ok(e) => e,
        Err(err) => {
            eprintln!("pick_bench: the scene did not evaluate: {err}");
            std::process::exit(1);
        }
    };
    let t = Instant::now();
    let index = PickIndex::new(&e);
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    let cam = Camera::perspective("p", DVec3::new(0.0, 0.6, 3.2), DVec3::new(0.0, 0.6, 0.0), 45.0);
    let rays: Vec<_> = (0..20)
        .flat_map(|i| (0..10).map(move |j| DVec2::new(i as f64 / 9.5 - 1.0, j as f64 / 4.5 - 1.0)))
        .filter_map(|ndc| ray_through(&cam, 16.0 / 9.0, ndc))
        .collect();
    let time = |f: &dyn Fn(&lathe_ui::pick::Ray) -> Option<lathe_ui::pick::Hit>| {
        let t = Instant::now();
        let hits = rays.iter().filter(|r| f(r).is_some()).count();
        (t.elapsed().as_secs_f64() * 1e3 / rays.len() as f64, hits)
    };
    let (fast, fast_hits) = time(&|r| index.pick(r));
    let (slow, slow_hits) = time(&|r| index.pick_exhaustive(r));
    assert_eq!(fast_hits, slow_hits, "the boxes changed the answer");
    println!(
        "{} triangles, {} rays ({} hits); index built in {build_ms:.1} ms",
        index.triangles(),
        rays.len(),
        fast_hits
    );
    println!("per click: boxes {fast:.3} ms, every triangle {slow:.2} ms, ratio {:.0}x", slow / fast);
}
