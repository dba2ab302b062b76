//! Exact ray intersection with the analytic shapes: sphere, box (cube, tray walls and
//! floor), capped cylinder (cylinder, cup), hemispherical shell (bowl). Each object is
//! prepared once per frame (its local frame and bounds), then tested per pixel.

use shared::Shape;

use crate::camera::V3;
use crate::scene::{Domain, SceneObject};

/// The nearest intersection of a ray with an object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter (depth, for primary rays).
    pub t: f32,
    /// Unit surface normal, facing the ray's origin side.
    pub normal: V3,
    /// True for an inner surface (inside a cup's opening or a bowl), shaded darker.
    pub interior: bool,
}

const EPS: f32 = 1e-5;

/// A ray origin in an object's frames (see [`Prepared::origin`]).
#[derive(Clone, Copy, Debug)]
pub struct Origin {
    oc: V3,
    local: V3,
}

/// An object ready for intersection: a local frame (x, y, z axes in world) and its parts.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Instance id.
    pub id: u8,
    /// World centre.
    pub centre: V3,
    /// Bounding sphere radius.
    pub bound: f32,
    axes: [V3; 3],
    /// The object's box in its local frame: centre offset and half extents.
    box_offset: V3,
    box_half: V3,
    parts: Parts,
}

#[derive(Clone, Debug)]
enum Parts {
    Sphere(f32),
    Box(V3),
    /// Boxes (centre, half extents) in the local frame.
    Boxes([(V3, V3); 5]),
    /// Capped cylinder along local z: radius, half-length, whether the +z cap is open.
    Cylinder(f32, f32, bool),
    /// Lower hemispherical shell of a radius.
    Bowl(f32),
}

impl Prepared {
    /// Prepares an object of a domain.
    pub fn new(o: &SceneObject, domain: Domain) -> Prepared {
        let d = domain.dims();
        let centre = V3::from(o.centre);
        let (c, s) = (o.yaw.cos(), o.yaw.sin());
        let mut axes = [V3::new(c, s, 0.0), V3::new(-s, c, 0.0), V3::z()];
        let r = o.radius;
        let parts = match o.shape {
            Shape::Sphere => Parts::Sphere(r),
            Shape::Cube => Parts::Box(V3::new(r, r, r)),
            Shape::Cylinder => Parts::Cylinder(r, r, false),
            Shape::Cup => {
                let a = V3::from(o.facing).normalize();
                let helper = if a.z.abs() < 0.9 { V3::z() } else { V3::x() };
                let u = helper.cross(&a).normalize();
                axes = [u, a.cross(&u), a];
                Parts::Cylinder(r, d.cup_half_length, true)
            }
            Shape::Bowl => Parts::Bowl(r),
            Shape::Tray => {
                let h = d.tray_height / 2.0;
                let w = d.tray_wall / 2.0;
                let f = d.tray_floor / 2.0;
                Parts::Boxes([
                    (V3::new(0.0, 0.0, -h + f), V3::new(r, r, f)),
                    (V3::new(r - w, 0.0, 0.0), V3::new(w, r, h)),
                    (V3::new(-r + w, 0.0, 0.0), V3::new(w, r, h)),
                    (V3::new(0.0, r - w, 0.0), V3::new(r, w, h)),
                    (V3::new(0.0, -r + w, 0.0), V3::new(r, w, h)),
                ])
            }
        };
        let (box_offset, box_half) = match parts {
            Parts::Sphere(r) => (V3::zeros(), V3::new(r, r, r)),
            Parts::Box(h) => (V3::zeros(), h),
            Parts::Boxes(_) => (V3::zeros(), V3::new(r, r, d.tray_height / 2.0)),
            Parts::Cylinder(r, h, _) => (V3::zeros(), V3::new(r, r, h)),
            // The bowl hangs below its rim centre.
            Parts::Bowl(r) => (V3::new(0.0, 0.0, -r / 2.0), V3::new(r, r, r / 2.0)),
        };
        Prepared { id: o.id, centre, bound: o.bounding_radius(domain), axes, box_offset, box_half, parts }
    }

    /// True for convex shapes, which cannot shadow their own lit side.
    pub fn is_convex(&self) -> bool {
        !matches!(self.parts, Parts::Boxes(_) | Parts::Bowl(_))
    }

    /// The eight corners of the object's oriented bounding box, in world coordinates.
    pub fn corners(&self) -> [V3; 8] {
        let c = self.centre
            + self.axes[0] * self.box_offset.x
            + self.axes[1] * self.box_offset.y
            + self.axes[2] * self.box_offset.z;
        std::array::from_fn(|k| {
            let s = |bit: usize, h: f32| if k & bit != 0 { h } else { -h };
            c + self.axes[0] * s(1, self.box_half.x)
                + self.axes[1] * s(2, self.box_half.y)
                + self.axes[2] * s(4, self.box_half.z)
        })
    }

    /// True if the ray can touch the bounding sphere before `t_max`.
    #[inline]
    pub fn may_hit(&self, origin: &V3, dir: &V3, t_max: f32) -> bool {
        let oc = origin - self.centre;
        let a = dir.norm_squared();
        let b = oc.dot(dir);
        let c = oc.norm_squared() - self.bound * self.bound;
        if c <= 0.0 {
            return true;
        }
        if b > 0.0 {
            return false;
        }
        let disc = b * b - a * c;
        disc >= 0.0 && (-b - disc.sqrt()) / a < t_max
    }

    /// A ray origin relative to this object: world offset and local coordinates. For
    /// primary rays the origin is the camera for every pixel, so this is done once.
    pub fn origin(&self, origin: &V3) -> Origin {
        let oc = origin - self.centre;
        Origin { oc, local: V3::new(oc.dot(&self.axes[0]), oc.dot(&self.axes[1]), oc.dot(&self.axes[2])) }
    }

    /// The nearest hit with `t` in (EPS, t_max).
    pub fn intersect(&self, origin: &V3, dir: &V3, t_max: f32) -> Option<Hit> {
        self.intersect_from(&self.origin(origin), dir, t_max)
    }

    /// As [`Prepared::intersect`], from an origin prepared by [`Prepared::origin`].
    pub fn intersect_from(&self, origin: &Origin, dir: &V3, t_max: f32) -> Option<Hit> {
        let oc = origin.oc;
        match self.parts {
            Parts::Sphere(r) => sphere(&oc, dir, r, t_max).map(|(t, n)| Hit { t, normal: n, interior: false }),
            Parts::Bowl(r) => bowl(&oc, dir, r, t_max),
            _ => {
                let o = origin.local;
                let d = V3::new(dir.dot(&self.axes[0]), dir.dot(&self.axes[1]), dir.dot(&self.axes[2]));
                let local = match &self.parts {
                    Parts::Box(h) => aabb(&o, &d, &inverse(&d), h, t_max).map(|(t, n)| (t, n, false)),
                    Parts::Boxes(boxes) => {
                        // One test against the whole tray's box first: most rays in its
                        // screen rectangle miss it.
                        let inv = inverse(&d);
                        if aabb(&o, &d, &inv, &self.box_half, t_max).is_none() && !inside(&o, &self.box_half) {
                            return None;
                        }
                        let mut best: Option<(f32, V3, bool)> = None;
                        for (c, h) in boxes {
                            let limit = best.map_or(t_max, |b| b.0);
                            if let Some((t, n)) = aabb(&(o - c), &d, &inv, h, limit) {
                                best = Some((t, n, false));
                            }
                        }
                        best
                    }
                    Parts::Cylinder(r, h, open) => cylinder(&o, &d, *r, *h, *open, t_max),
                    Parts::Sphere(_) | Parts::Bowl(_) => None,
                };
                local.map(|(t, n, interior)| Hit {
                    t,
                    normal: self.axes[0] * n.x + self.axes[1] * n.y + self.axes[2] * n.z,
                    interior,
                })
            }
        }
    }
}

fn sphere(oc: &V3, dir: &V3, r: f32, t_max: f32) -> Option<(f32, V3)> {
    let a = dir.norm_squared();
    let b = oc.dot(dir);
    let c = oc.norm_squared() - r * r;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t > EPS && t < t_max).then(|| (t, (oc + dir * t) / r))
}

fn bowl(oc: &V3, dir: &V3, r: f32, t_max: f32) -> Option<Hit> {
    let a = dir.norm_squared();
    let b = oc.dot(dir);
    let c = oc.norm_squared() - r * r;
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // The outer surface below the rim, else the inner surface seen through the opening.
    for (t, interior) in [((-b - sq) / a, false), ((-b + sq) / a, true)] {
        if t > EPS && t < t_max {
            let p = oc + dir * t;
            if p.z <= 0.0 {
                let n = p / r;
                return Some(Hit { t, normal: if interior { -n } else { n }, interior });
            }
        }
    }
    None
}

fn inverse(d: &V3) -> V3 {
    V3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z)
}

fn inside(o: &V3, h: &V3) -> bool {
    o.x.abs() <= h.x && o.y.abs() <= h.y && o.z.abs() <= h.z
}

/// Slab test against an axis-aligned box of half extents `h` centred at the origin;
/// `inv` is `1 / d` per axis.
fn aabb(o: &V3, d: &V3, inv: &V3, h: &V3, t_max: f32) -> Option<(f32, V3)> {
    let mut t0 = f32::NEG_INFINITY;
    let mut t1 = t_max;
    let mut normal = V3::zeros();
    for i in 0..3 {
        if d[i].abs() < 1e-12 {
            if o[i].abs() > h[i] {
                return None;
            }
            continue;
        }
        let (mut near, mut far) = ((-h[i] - o[i]) * inv[i], (h[i] - o[i]) * inv[i]);
        let mut sign = -1.0;
        if near > far {
            std::mem::swap(&mut near, &mut far);
            sign = 1.0;
        }
        if near > t0 {
            t0 = near;
            normal = V3::zeros();
            normal[i] = sign;
        }
        t1 = t1.min(far);
        if t0 > t1 {
            return None;
        }
    }
    (t0 > EPS && t0 < t_max).then_some((t0, normal))
}

/// A capped cylinder along z: radius `r`, half-length `h`; with `open`, the +z cap is
/// the opening and shows the dark interior.
fn cylinder(o: &V3, d: &V3, r: f32, h: f32, open: bool, t_max: f32) -> Option<(f32, V3, bool)> {
    let mut best: Option<(f32, V3, bool)> = None;
    let a = d.x * d.x + d.y * d.y;
    if a > 1e-12 {
        let b = o.x * d.x + o.y * d.y;
        let c = o.x * o.x + o.y * o.y - r * r;
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let z = o.z + t * d.z;
            if t > EPS && t < t_max && z.abs() <= h {
                best = Some((t, V3::new((o.x + t * d.x) / r, (o.y + t * d.y) / r, 0.0), false));
            }
        }
    }
    if d.z.abs() > 1e-12 {
        for (zc, nz) in [(h, 1.0), (-h, -1.0)] {
            let t = (zc - o.z) / d.z;
            let limit = best.map_or(t_max, |b| b.0);
            if t > EPS && t < limit {
                let (x, y) = (o.x + t * d.x, o.y + t * d.y);
                if x * x + y * y <= r * r {
                    best = Some((t, V3::new(0.0, 0.0, nz), open && nz > 0.0));
                }
            }
        }
    }
    best
}
