//! Exact ray intersection with the analytic shapes: sphere, box (cube, tray walls and
//! floor), capped cylinder (cylinder, cup), hemispherical shell (bowl). Each object is
//! prepared once per frame (its local frame and bounds), then tested per pixel.

use crate::geometry::scene::Geometry as _;
use shared::Shape;

use crate::geometry::scene::{Domain, SceneObject};
use crate::sensing::camera::V3;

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

    /// Points whose convex hull, seen from `eye` (`Some`) or cast along a direction
    /// (`None` eye: a directional light), contains the object's silhouette: a
    /// circumscribed octagon of a sphere's horizon circle, a circumscribed octagonal
    /// prism of a cylinder, else the bounding box's corners. Returns the count used.
    pub fn outline(&self, eye: Option<&V3>, light: &V3, out: &mut [V3; 16]) -> usize {
        // An octagon circumscribing a circle of radius rho reaches rho / cos(22.5 deg).
        let k = 1.0 / (std::f32::consts::PI / 8.0).cos();
        let octagon = |centre: V3, a: V3, b: V3, rho: f32, out: &mut [V3]| {
            for (i, o) in out.iter_mut().enumerate().take(8) {
                let t = i as f32 * std::f32::consts::FRAC_PI_4;
                *o = centre + (a * t.cos() + b * t.sin()) * (rho * k);
            }
        };
        match self.parts {
            Parts::Sphere(r) => {
                // The horizon seen from the eye, or the terminator under the light.
                let (axis, centre, rho) = match eye {
                    Some(e) => {
                        let d = e - self.centre;
                        let dist = d.norm();
                        if dist <= r * 1.0001 {
                            return self.corners_into(out);
                        }
                        let axis = d / dist;
                        (axis, self.centre + axis * (r * r / dist), r * (1.0 - (r / dist).powi(2)).sqrt())
                    }
                    None => (*light, self.centre, r),
                };
                let helper = if axis.z.abs() < 0.9 { V3::z() } else { V3::x() };
                let a = helper.cross(&axis).normalize();
                let b = axis.cross(&a);
                octagon(centre, a, b, rho, &mut out[..8]);
                8
            }
            Parts::Cylinder(r, h, _) => {
                let (a, b, z) = (self.axes[0], self.axes[1], self.axes[2]);
                octagon(self.centre + z * h, a, b, r, &mut out[..8]);
                octagon(self.centre - z * h, a, b, r, &mut out[8..16]);
                16
            }
            _ => self.corners_into(out),
        }
    }

    fn corners_into(&self, out: &mut [V3; 16]) -> usize {
        out[..8].copy_from_slice(&self.corners());
        8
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
                        let inv = inverse(&d);
                        if !inside(&o, &self.box_half) {
                            tray_from_outside(&o, &d, &inv, &self.box_half, boxes, t_max)
                        } else {
                            // From inside the tray's box (a shadow ray from its floor):
                            // the nearest of its five parts.
                            let mut best: Option<(f32, V3, bool)> = None;
                            for (c, h) in boxes {
                                let limit = best.map_or(t_max, |b| b.0);
                                if let Some((t, n)) = aabb(&(o - c), &d, &inv, h, limit) {
                                    best = Some((t, n, false));
                                }
                            }
                            best
                        }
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

/// The ray-sphere quadratic: (a, b, sqrt of the discriminant) with roots (-b -+ sq) / a.
fn sphere_roots(oc: &V3, dir: &V3, r: f32) -> Option<(f32, f32, f32)> {
    let a = dir.norm_squared();
    let b = oc.dot(dir);
    let disc = b * b - a * (oc.norm_squared() - r * r);
    (disc >= 0.0).then(|| (a, b, disc.sqrt()))
}

fn sphere(oc: &V3, dir: &V3, r: f32, t_max: f32) -> Option<(f32, V3)> {
    let (a, b, sq) = sphere_roots(oc, dir, r)?;
    let t = (-b - sq) / a;
    (t > EPS && t < t_max).then(|| (t, (oc + dir * t) / r))
}

fn bowl(oc: &V3, dir: &V3, r: f32, t_max: f32) -> Option<Hit> {
    let (a, b, sq) = sphere_roots(oc, dir, r)?;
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

/// A tray hit from outside its box, exactly, with two slab tests instead of five: the
/// outer box's entry is the hit unless it is the open top inside the rim, in which case
/// the ray hits where it leaves the hollow (floor or inner wall). `boxes` are the tray's
/// parts: floor first, then the walls.
fn tray_from_outside(
    o: &V3,
    d: &V3,
    inv: &V3,
    outer: &V3,
    boxes: &[(V3, V3); 5],
    t_max: f32,
) -> Option<(f32, V3, bool)> {
    let (t0, n0) = aabb(o, d, inv, outer, t_max)?;
    if n0.z <= 0.5 {
        return Some((t0, n0, false));
    }
    let p = o + d * t0;
    let inner = outer.x - 2.0 * boxes[1].1.x;
    if p.x.abs() > inner || p.y.abs() > inner {
        return Some((t0, n0, false));
    }
    let floor_top = boxes[0].0.z + boxes[0].1.z;
    let far = |o: f32, d: f32, inv: f32, lo: f32, hi: f32| if d > 0.0 { (hi - o) * inv } else { (lo - o) * inv };
    let tx = if d.x.abs() > 1e-12 { far(o.x, d.x, inv.x, -inner, inner) } else { f32::INFINITY };
    let ty = if d.y.abs() > 1e-12 { far(o.y, d.y, inv.y, -inner, inner) } else { f32::INFINITY };
    let tz = if d.z < -1e-12 { (floor_top - o.z) * inv.z } else { f32::INFINITY };
    let (t, n) = if tz <= tx && tz <= ty {
        (tz, V3::z())
    } else if tx <= ty {
        (tx, V3::new(-d.x.signum(), 0.0, 0.0))
    } else {
        (ty, V3::new(0.0, -d.y.signum(), 0.0))
    };
    (t > EPS && t < t_max).then_some((t, n, false))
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
    // Branch-free slabs: a zero direction component gives an infinite `inv`, so its
    // slab is (-inf, inf) from inside and empty from outside, as it should be.
    let mut near = [0.0f32; 3];
    let mut far = [0.0f32; 3];
    for i in 0..3 {
        if d[i] == 0.0 && o[i].abs() > h[i] {
            return None;
        }
        let (a, b) = ((-h[i] - o[i]) * inv[i], (h[i] - o[i]) * inv[i]);
        near[i] = if a < b { a } else { b };
        far[i] = if a < b { b } else { a };
    }
    let axis = if near[0] >= near[1] && near[0] >= near[2] {
        0
    } else if near[1] >= near[2] {
        1
    } else {
        2
    };
    let t0 = near[axis];
    let t1 = far[0].min(far[1]).min(far[2]).min(t_max);
    if t0 > t1 || t0 <= EPS || t0 >= t_max {
        return None;
    }
    let mut normal = V3::zeros();
    normal[axis] = -d[axis].signum();
    Some((t0, normal))
}

/// A capped cylinder along z: radius `r`, half-length `h`; with `open`, the +z cap is
/// the opening and shows the dark interior.
fn cylinder(o: &V3, d: &V3, r: f32, h: f32, open: bool, t_max: f32) -> Option<(f32, V3, bool)> {
    // From outside the cap slab, a ray that meets the facing cap's disc enters there:
    // that is the nearest hit, and the side need not be tested.
    if o.z.abs() > h && d.z.abs() > 1e-12 {
        let (zc, nz) = if o.z > 0.0 { (h, 1.0) } else { (-h, -1.0) };
        let t = (zc - o.z) / d.z;
        let (x, y) = (o.x + t * d.x, o.y + t * d.y);
        if t > EPS && x * x + y * y <= r * r {
            return (t < t_max).then_some((t, V3::new(0.0, 0.0, nz), open && nz > 0.0));
        }
    }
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
