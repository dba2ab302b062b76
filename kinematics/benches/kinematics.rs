//! `cargo bench -p kinematics`: FK, Jacobian and one IK step (median and p99), with a
//! textbook 4x4-matrix FK as the baseline measured in the same run, and the heap
//! allocations each call makes (counted by a wrapping global allocator).

use std::hint::black_box;
use std::time::Instant;

use kinematics::{Arm, IkSettings, IkSolver, JointVector, pr2};
use nalgebra::Matrix4;

#[global_allocator]
static PROBE: testkit::CountingAllocator = testkit::CountingAllocator::new();

/// Per-call nanoseconds: `batches` samples, each the mean of `per_batch` calls.
fn sample(batches: usize, per_batch: usize, mut f: impl FnMut(usize)) -> (f64, f64, f64) {
    let mut ns = Vec::with_capacity(batches);
    PROBE.start();
    for b in 0..batches {
        let t = Instant::now();
        for i in 0..per_batch {
            f(b * per_batch + i);
        }
        ns.push(t.elapsed().as_nanos() as f64 / per_batch as f64);
    }
    let allocs = PROBE.stop().0 as f64 / (batches * per_batch) as f64;
    ns.sort_by(f64::total_cmp);
    (ns[ns.len() / 2], ns[(ns.len() * 99) / 100], allocs)
}

/// The textbook way: 4x4 homogeneous matrices, rebuilt and multiplied per joint.
fn fk_matrix4(arm: &Arm<7>, q: &JointVector<7>) -> Matrix4<f64> {
    let mut t = Matrix4::<f64>::identity();
    for (j, &qi) in arm.joints().iter().zip(q.iter()) {
        t = t * j.origin.to_homogeneous() * j.motion(qi).to_homogeneous();
    }
    let tip: Matrix4<f64> = arm.tip_offset().to_homogeneous();
    t * tip
}

fn main() {
    let arm = pr2::right_arm(pr2::DEFAULT_TORSO).unwrap();
    let qs: Vec<JointVector<7>> =
        (0..1024).map(|k| JointVector::<7>::from_fn(|i, _| ((k * 7 + i) as f64 * 0.618).sin() * 0.8 - 0.4)).collect();
    for q in &qs {
        let d = (fk_matrix4(&arm, q) - arm.fk(q).to_homogeneous()).amax();
        assert!(d < 1e-12, "the baseline computes the same pose ({d:e})");
    }

    println!("kinematics benchmark (one thread; per call; {} CPU)", std::env::consts::ARCH);
    println!("{:<28} {:>12} {:>12} {:>14}", "", "median ns", "p99 ns", "allocs/call");
    let base = sample(2000, 200, |i| {
        black_box(fk_matrix4(&arm, black_box(&qs[i % 1024])));
    });
    let fk = sample(2000, 200, |i| {
        black_box(arm.fk(black_box(&qs[i % 1024])));
    });
    let jac = sample(2000, 200, |i| {
        black_box(arm.fk_jacobian(black_box(&qs[i % 1024])));
    });
    let mut ik = IkSolver::new(&arm, IkSettings { dt: 0.001, ..Default::default() });
    let targets: Vec<_> = qs.iter().map(|q| arm.fk(&(q * 0.9))).collect();
    let step = sample(10_000, 1, |i| {
        black_box(ik.step(&arm, black_box(&qs[i % 1024]), &targets[(i + 1) % 1024]));
    });
    for (name, (med, p99, allocs)) in
        [("FK, 4x4 matrices (baseline)", base), ("FK", fk), ("FK + Jacobian", jac), ("IK step (clarabel QP)", step)]
    {
        println!("{name:<28} {med:>12.0} {p99:>12.0} {allocs:>14.2}");
    }
    println!("FK speed-up over the 4x4 baseline, same run: {:.2}x (median)", base.0 / fk.0);
    println!(
        "IK step allocations: {:.2} per call (clarabel 0.11 solve() resets its timer map each call; \
         the closed loop decides how the runtime deals with it)",
        step.2
    );
}
