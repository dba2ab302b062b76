//! Renders a few BlocksWorld scenes to `out/look.png` for a person to look at:
//! `cargo run --release -p hil-sim --example look`.

use canvas::Canvas;
use world::Placement;
use world::render_scene;

fn main() {
    let p = Placement::default();
    let side = 128;
    let mut canvas = Canvas::new(side * 4, side * 2, [0, 0, 0]);
    for k in 0..8 {
        let scene = p.scene(0, k);
        let image = render_scene(&scene, side);
        canvas.blit(&image, (k as usize % 4) * side, (k as usize / 4) * side, k >= 4);
    }
    std::fs::create_dir_all("out").unwrap();
    canvas.save(std::path::Path::new("out/look.png")).unwrap();
    println!("wrote out/look.png");
}
