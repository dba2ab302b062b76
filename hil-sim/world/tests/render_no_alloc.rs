//! The renderer allocates nothing per frame once its buffers have grown. Alone in its
//! test binary: the counting allocator counts every thread's allocations, so another
//! test running beside it would be counted too.

use shared::dataset::Image;
use world::{Camera, Domain, Placement, Renderer};

#[global_allocator]
static ALLOCATOR: testkit::CountingAllocator = testkit::CountingAllocator::new();

#[test]
fn frames_after_the_first_of_the_same_size_allocate_nothing() {
    let camera = Camera::for_domain(Domain::BlocksWorld, 64, 64);
    let scenes: Vec<_> = (0..3).map(|i| Placement::default().scene(5, i)).collect();
    let mut renderer = Renderer::default();
    let mut image = Image::new(64, 64);
    for s in &scenes {
        renderer.render(s, &camera, &mut image);
    }
    ALLOCATOR.start();
    for s in &scenes {
        renderer.render(s, &camera, &mut image);
    }
    assert_eq!(ALLOCATOR.stop(), (0, 0), "allocations, frees of three more frames");
}
