//! Renders 200 BlocksWorld scenes 10 times (a profiling target for the renderer):
//! `cargo run --release -p hil-sim --example render_loop`.
use shared::dataset::Image;
use world::Camera;
use world::Domain;
use world::Placement;
use world::Renderer;
fn main() {
    let scenes: Vec<_> = (0..200).map(|i| Placement::default().scene(0, i)).collect();
    let camera = Camera::for_domain(Domain::BlocksWorld, 128, 128);
    let mut r = Renderer::default();
    let mut image = Image::new(128, 128);
    let t = std::time::Instant::now();
    for _ in 0..10 {
        for s in &scenes {
            r.render(s, &camera, &mut image);
        }
    }
    println!("{:.0} frames/s", 2000.0 / t.elapsed().as_secs_f64());
    let empty = world::Scene { domain: Domain::BlocksWorld, objects: vec![] };
    let t = std::time::Instant::now();
    for _ in 0..2000 {
        r.render(&empty, &camera, &mut image);
    }
    println!("{:.0} frames/s with no objects (the table path alone)", 2000.0 / t.elapsed().as_secs_f64());
}
