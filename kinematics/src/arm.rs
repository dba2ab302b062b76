//! A fixed-size serial arm: forward kinematics and the geometric Jacobian in nalgebra
//! fixed-size types, without allocation.

use nalgebra::{Isometry3, SMatrix, SVector, Vector3};

use crate::body::LinkCapsule;
use crate::joint::{Joint, JointKind};
use shared::Capsule;

/// Joint positions of an `N`-joint arm.
pub type JointVector<const N: usize> = SVector<f64, N>;
/// The 6 x N geometric Jacobian: rows 0..3 linear velocity of the tip, rows 3..6 angular
/// velocity, both in the base frame.
pub type Jacobian<const N: usize> = SMatrix<f64, 6, N>;

/// An arm of `N` movable joints from a base link to a tip link.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm<const N: usize> {
    base: String,
    tip: String,
    joints: [Joint; N],
    tip_offset: Isometry3<f64>,
    body: Vec<LinkCapsule>,
}

impl<const N: usize> Arm<N> {
    /// An arm from its joints (see [`crate::SerialChain::into_arm`]).
    pub fn new(base: String, tip: String, joints: [Joint; N], tip_offset: Isometry3<f64>) -> Arm<N> {
        Arm { base, tip, joints, tip_offset, body: Vec::new() }
    }

    /// The arm with the collision capsules of its links.
    pub fn with_body(mut self, body: Vec<LinkCapsule>) -> Arm<N> {
        self.body = body;
        self
    }

    /// The collision capsules of its links.
    pub fn body(&self) -> &[LinkCapsule] {
        &self.body
    }

    /// Each joint's moving frame (after its motion) in the base frame at `q`.
    pub fn frames(&self, q: &JointVector<N>) -> [Isometry3<f64>; N] {
        let mut t = Isometry3::identity();
        let mut out = [Isometry3::identity(); N];
        for (o, (j, &qi)) in out.iter_mut().zip(self.joints.iter().zip(q.iter())) {
            t *= j.transform(qi);
            *o = t;
        }
        out
    }

    /// Writes the body's capsules in the base frame at `q` into `out`; returns how many
    /// (at most `out.len()`; the rest are left off).
    pub fn place_body(&self, q: &JointVector<N>, out: &mut [Capsule]) -> usize {
        let frames = self.frames(q);
        let n = self.body.len().min(out.len());
        for (o, c) in out.iter_mut().zip(&self.body) {
            *o = c.place(&frames);
        }
        n
    }

    /// The base link.
    pub fn base(&self) -> &str {
        &self.base
    }

    /// The tip link.
    pub fn tip(&self) -> &str {
        &self.tip
    }

    /// The joints, base first.
    pub fn joints(&self) -> &[Joint; N] {
        &self.joints
    }

    /// The fixed transform from the last movable joint's frame to the tip.
    pub fn tip_offset(&self) -> &Isometry3<f64> {
        &self.tip_offset
    }

    /// The tip pose in the base frame.
    pub fn fk(&self, q: &JointVector<N>) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for (j, &qi) in self.joints.iter().zip(q.iter()) {
            t *= j.transform(qi);
        }
        t * self.tip_offset
    }

    /// The tip pose and the geometric Jacobian at `q`.
    pub fn fk_jacobian(&self, q: &JointVector<N>) -> (Isometry3<f64>, Jacobian<N>) {
        let mut t = Isometry3::identity();
        let mut axes = [Vector3::zeros(); N];
        let mut points = [Vector3::zeros(); N];
        for (i, (j, &qi)) in self.joints.iter().zip(q.iter()).enumerate() {
            // The joint axis is fixed in the frame after `origin`; the joint's own
            // motion does not move it.
            let frame = t * j.origin;
            axes[i] = frame.rotation * j.axis.into_inner();
            points[i] = frame.translation.vector;
            t = frame * j.motion(qi);
        }
        let tip = t * self.tip_offset;
        let p = tip.translation.vector;
        let mut jac = Jacobian::<N>::zeros();
        for (i, j) in self.joints.iter().enumerate() {
            let (lin, ang) = match j.kind {
                JointKind::Revolute | JointKind::Continuous => (axes[i].cross(&(p - points[i])), axes[i]),
                JointKind::Prismatic => (axes[i], Vector3::zeros()),
            };
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
        }
        (tip, jac)
    }

    /// True when every joint is within its hard position limits.
    pub fn within_limits(&self, q: &JointVector<N>) -> bool {
        self.joints.iter().zip(q.iter()).all(|(j, &qi)| j.limits.contains(qi))
    }
}
