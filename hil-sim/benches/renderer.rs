//! `cargo bench -p hil-sim --bench renderer`: frames per second of the CPU renderer at
//! 128 x 128 on one thread over 200 BlocksWorld scenes, against the same renderer with
//! culling off (every pixel tests every object) in the same run; the images must agree.

use std::hint::black_box;
use std::time::Instant;

use shared::dataset::Image;
use world::Camera;
use world::Domain;
use world::Placement;
use world::Renderer;

fn fps(renderer: &mut Renderer, scenes: &[world::Scene], camera: &Camera, rounds: usize) -> f64 {
    let mut image = Image::new(camera.width, camera.height);
    let t = Instant::now();
    for _ in 0..rounds {
        for s in scenes {
            renderer.render(s, camera, &mut image);
            black_box(&image);
        }
    }
    (rounds * scenes.len()) as f64 / t.elapsed().as_secs_f64()
}

fn main() {
    let side = 128;
    let scenes: Vec<_> = (0..200).map(|i| Placement::default().scene(0, i)).collect();
    let camera = Camera::for_domain(Domain::BlocksWorld, side, side);
    let mut fast = Renderer::default();
    let mut slow = Renderer::default().without_culling();
    let (mut a, mut b) = (Image::new(side, side), Image::new(side, side));
    for s in &scenes {
        fast.render(s, &camera, &mut a);
        slow.render(s, &camera, &mut b);
        assert_eq!(a, b, "culling must not change the image");
    }
    let culled = fps(&mut fast, &scenes, &camera, 10);
    let brute = fps(&mut slow, &scenes, &camera, 3);
    println!("renderer, {side}x{side}, one thread, 200 BlocksWorld scenes");
    println!("  culled (shipped):       {culled:8.0} frames/s  ({:.3} ms/frame)", 1e3 / culled);
    println!("  no culling (baseline):  {brute:8.0} frames/s  ({:.3} ms/frame)", 1e3 / brute);
    println!("  speed-up, same run:     {:8.2}x", culled / brute);
    println!("  target >= 2000 frames/s: {}", if culled >= 2000.0 { "met" } else { "NOT met" });
}
