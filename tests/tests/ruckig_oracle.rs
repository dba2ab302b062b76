//! rsruckig (the pure-Rust port the control cycle uses) against the C++ Ruckig library
//! on 1000 seeded random 7-DoF state-to-state problems: the same outcome, the same
//! duration (1e-9 relative) and the same states along the way (1e-7).

use rsruckig::prelude::*;

const DOF: usize = 7;

#[test]
fn rsruckig_matches_cpp_ruckig_on_1000_random_problems() {
    let mut rng = shared::SplitMix64::new(2026);
    let mut rs = Ruckig::<DOF, ThrowErrorHandler>::new(None, 0.001);
    let mut cpp = ruckig::Ruckig::new_direct_and_offline(DOF);
    let (mut solved, mut worst_duration, mut worst_state) = (0, 0.0f64, 0.0f64);
    for case in 0..1000 {
        let mut a = InputParameter::<DOF>::new(None);
        let mut b = ruckig::InputParameter::new(DOF);
        for d in 0..DOF {
            // PR2-like joint ranges and limits, with non-zero start and target motion.
            let v = [rng.uniform(-2.0, 2.0), rng.uniform(-0.5, 0.5), rng.uniform(-1.0, 1.0)];
            let t = [rng.uniform(-2.0, 2.0), rng.uniform(-0.5, 0.5), rng.uniform(-1.0, 1.0)];
            let lim = [rng.uniform(1.0, 3.6), rng.uniform(2.0, 10.0), rng.uniform(5.0, 50.0)];
            a.current_position[d] = v[0];
            a.current_velocity[d] = v[1];
            a.current_acceleration[d] = v[2];
            a.target_position[d] = t[0];
            a.target_velocity[d] = t[1];
            a.target_acceleration[d] = t[2];
            a.max_velocity[d] = lim[0];
            a.max_acceleration[d] = lim[1];
            a.max_jerk[d] = lim[2];
            b.current_position[d] = v[0];
            b.current_velocity[d] = v[1];
            b.current_acceleration[d] = v[2];
            b.target_position[d] = t[0];
            b.target_velocity[d] = t[1];
            b.target_acceleration[d] = t[2];
            b.max_velocity[d] = lim[0];
            b.max_acceleration[d] = lim[1];
            b.max_jerk[d] = lim[2];
        }
        let mut ta = Trajectory::<DOF>::new(None);
        let mut tb = ruckig::Trajectory::new_direct(DOF);
        let ra = rs.calculate(&a, &mut ta);
        let rb = cpp.calculate(&mut b, &mut tb);
        let ok_b = matches!(rb, ruckig::Result::Working | ruckig::Result::Finished);
        assert_eq!(ra.is_ok(), ok_b, "case {case}: rsruckig {ra:?}, C++ {rb:?}");
        if !ok_b {
            continue;
        }
        solved += 1;
        let (da, db) = (ta.get_duration(), tb.get_duration());
        let rel = (da - db).abs() / db.max(1e-9);
        worst_duration = worst_duration.max(rel);
        assert!(rel <= 1e-9, "case {case}: duration {da} vs {db}");
        for k in 0..=10 {
            let time = db * k as f64 / 10.0;
            let mut p = DataArrayOrVec::<f64, DOF>::new(None, 0.0);
            let mut v = DataArrayOrVec::<f64, DOF>::new(None, 0.0);
            ta.at_time(time, &mut Some(&mut p), &mut Some(&mut v), &mut None, &mut None, &mut None);
            let (pb, vb, _) = tb.at_time(time);
            for d in 0..DOF {
                let e = (p[d] - pb[d]).abs().max((v[d] - vb[d]).abs());
                worst_state = worst_state.max(e);
                assert!(e <= 1e-7, "case {case} t {time} dof {d}: ({}, {}) vs ({}, {})", p[d], v[d], pb[d], vb[d]);
            }
        }
    }
    eprintln!(
        "{solved}/1000 solved by both; worst duration difference {worst_duration:.1e} relative, worst state {worst_state:.1e}"
    );
    assert!(solved >= 990, "only {solved} problems solved");
}
