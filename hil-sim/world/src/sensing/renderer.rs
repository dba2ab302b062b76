//! The CPU RGB-D renderer: per-pixel ray casting against the analytic shapes, Lambertian
//! shading with a specular term for metal, one directional light with shadows, sRGB
//! gamma; outputs RGB, depth along the optical axis (m) and the instance-id image.
//!
//! Speed comes from culling, not approximation: each object's bounding sphere is
//! projected to a screen rectangle once per frame, so a pixel tests only the objects
//! whose rectangle holds it; shadow rays test bounding spheres before shapes.

use shared::{Colour, Material, Shape};

use crate::geometry::hull::Hull;
use crate::geometry::scene::{Domain, Scene, SceneObject};
use crate::geometry::shapes::{Hit, Origin, Prepared};
use crate::sensing::camera::{Camera, V3};
use crate::sensing::robot_body::BodyPart;

/// Depth written where a ray meets nothing (m): finite, as the messages require.
pub(crate) const FAR_DEPTH: f32 = 100.0;

use shared::dataset::Image;

/// The scene's light: a direction toward it and how strong the ambient term is.
#[derive(Clone, Copy, Debug)]
pub struct Light {
    /// Unit direction from the scene toward the light.
    pub toward: V3,
    /// Ambient fraction.
    pub ambient: f32,
}

impl Default for Light {
    fn default() -> Self {
        // Up, left and a little behind the camera's side, as CLEVR's key light.
        Light { toward: V3::new(-0.45, -0.35, 0.82).normalize(), ambient: 0.28 }
    }
}

/// The sRGB value of a base colour.
pub(crate) fn base_rgb(colour: Colour) -> [u8; 3] {
    match colour {
        Colour::Red => [173, 35, 35],
        Colour::Blue => [42, 75, 215],
        Colour::Green => [29, 105, 20],
        Colour::Yellow => [255, 238, 51],
        Colour::Gray => [168, 168, 168],
        Colour::Purple => [129, 38, 192],
    }
}

const TABLE_RGB: [u8; 3] = [150, 140, 125];
const SKY_RGB: [u8; 3] = [200, 210, 225];
const GAMMA_LUT_SIZE: usize = 4096;

/// Lookup tables for sRGB <-> linear, built once.
struct Gamma {
    to_srgb: Vec<u8>,
}

impl Gamma {
    fn new() -> Gamma {
        let to_srgb = (0..GAMMA_LUT_SIZE)
            .map(|i| {
                let l = i as f32 / (GAMMA_LUT_SIZE - 1) as f32;
                (l.powf(1.0 / 2.2) * 255.0 + 0.5) as u8
            })
            .collect();
        Gamma { to_srgb }
    }

    #[inline]
    fn encode(&self, linear: f32) -> u8 {
        let i = (linear.clamp(0.0, 1.0) * (GAMMA_LUT_SIZE - 1) as f32) as usize;
        self.to_srgb[i]
    }
}

fn linear(c: [u8; 3]) -> V3 {
    V3::new((c[0] as f32 / 255.0).powf(2.2), (c[1] as f32 / 255.0).powf(2.2), (c[2] as f32 / 255.0).powf(2.2))
}

/// What a frame's objects look like once prepared.
struct Surface {
    albedo: V3,
    metal: bool,
}

/// A reusable renderer (its lookup tables and per-frame scratch live here, so the
/// per-frame work allocates nothing once warmed up).
pub struct Renderer {
    gamma: Gamma,
    light: Light,
    prepared: Vec<Prepared>,
    surfaces: Vec<Surface>,
    rects: Vec<[i32; 4]>,
    shadow_rects: Vec<[f32; 4]>,
    /// Each shadow footprint's screen rectangle, for a per-row preselection.
    shadow_screen: Vec<[i32; 4]>,
    /// Per object, the objects that may shadow a point of it (bit j for object j).
    casters: Vec<u64>,
    /// Each object's projected bounding box, when every corner is in front of the camera.
    hulls: Vec<Option<Hull>>,
    /// Each object's shadow on the table as seen in the image, when it can be mapped.
    shadow_hulls: Vec<Option<Hull>>,
    /// The camera's position relative to each object.
    eye_origins: Vec<Origin>,
    cull: bool,
    rays: RayCache,
    /// The arm in view ([`Renderer::set_robot`]): drawn with the background's id.
    robot: Vec<BodyPart>,
    robot_rects: Vec<[i32; 4]>,
    /// One row's spans, kept between rows and frames.
    rows: RowSpans,
}

/// What every pixel of a frame shares.
struct FrameConstants {
    table_z: f32,
    table_lit: [u8; 3],
    table_dark: [u8; 3],
    sky: [u8; 3],
}

/// One image row's candidates: (object, first column, last column) for the objects and
/// the shadows whose span holds the row, and the merged columns they cover.
#[derive(Default)]
struct RowSpans {
    objects: Vec<(usize, i32, i32)>,
    shadows: Vec<(usize, i32, i32)>,
    covered: Vec<(i32, i32)>,
}

/// Per-pixel ray directions and table-plane hits of one camera and table height, kept
/// while they stay the same (a dataset renders thousands of frames through one camera).
#[derive(Default)]
struct RayCache {
    key: Option<(Camera, u32)>,
    dirs: Vec<V3>,
    /// Depth of the table plane along each ray (infinite if it points up).
    table_t: Vec<f32>,
    /// Where each ray meets the table, x and y.
    table_xy: Vec<[f32; 2]>,
}

impl RayCache {
    fn update(&mut self, camera: &Camera, table_z: f32) {
        let key = (*camera, table_z.to_bits());
        if self.key == Some(key) {
            return;
        }
        let (w, h) = (camera.width, camera.height);
        self.dirs.clear();
        self.table_t.clear();
        self.table_xy.clear();
        for v in 0..h {
            for u in 0..w {
                let dir = camera.ray(u, v);
                let t = if dir.z < -1e-9 { (table_z - camera.eye.z) / dir.z } else { f32::INFINITY };
                self.dirs.push(dir);
                self.table_t.push(t);
                self.table_xy.push([camera.eye.x + dir.x * t, camera.eye.y + dir.y * t]);
            }
        }
        self.key = Some(key);
    }
}

impl Default for Renderer {
    fn default() -> Self {
        Renderer::new(Light::default())
    }
}

impl Renderer {
    /// A renderer with a light.
    pub fn new(light: Light) -> Renderer {
        Renderer {
            gamma: Gamma::new(),
            light,
            prepared: Vec::new(),
            surfaces: Vec::new(),
            rects: Vec::new(),
            shadow_rects: Vec::new(),
            shadow_screen: Vec::new(),
            hulls: Vec::new(),
            shadow_hulls: Vec::new(),
            casters: Vec::new(),
            eye_origins: Vec::new(),
            cull: true,
            rays: RayCache::default(),
            robot: Vec::new(),
            robot_rects: Vec::new(),
            rows: RowSpans::default(),
        }
    }

    /// The arm's parts the next frames show (none by default: a dataset's scenes have
    /// no robot in them). A real camera labels no pixel of them as an object, so they
    /// carry the background's instance id.
    pub fn set_robot(&mut self, parts: &[BodyPart]) {
        self.robot.clear();
        self.robot.extend_from_slice(parts);
    }

    /// Turns screen-rectangle and bounding-sphere culling off (every pixel tests every
    /// object): the same image, the benchmark's baseline.
    pub fn without_culling(mut self) -> Renderer {
        self.cull = false;
        self
    }

    /// Renders `scene` through `camera` into `out` (resized to the camera's size). Its
    /// buffers (prepared objects, ray cache, per-row spans) are kept between frames, so a
    /// frame of an unchanged size allocates nothing once they have grown.
    pub fn render(&mut self, scene: &Scene, camera: &Camera, out: &mut Image) {
        let (w, h) = (camera.width, camera.height);
        if out.width != w || out.height != h {
            *out = Image::new(w, h);
        }
        self.prepare(scene, camera);
        let frame = self.frame_constants(scene);
        self.rays.update(camera, frame.table_z);
        self.robot_rects.clear();
        for part in &self.robot {
            let full = [0, 0, w as i32 - 1, h as i32 - 1];
            self.robot_rects.push(if self.cull { screen_rect(camera, &part.corners()) } else { full });
        }
        let mut rows = std::mem::take(&mut self.rows);
        for v in 0..h {
            self.render_row(v, camera, &frame, &mut rows, out);
        }
        self.rows = rows;
    }

    /// What every pixel of this frame shares: the table's two shades and the sky.
    fn frame_constants(&self, scene: &Scene) -> FrameConstants {
        // The table is matte and flat: its colour is one of two constants, lit or in
        // shadow, so a table pixel costs a plane intersection and a shadow test.
        let table = linear(TABLE_RGB);
        let l = self.light;
        let lit = table * (l.ambient + (1.0 - l.ambient) * l.toward.z.max(0.0));
        let dark = table * l.ambient;
        FrameConstants {
            table_z: scene.domain.table_z(),
            table_lit: self.encode(&lit),
            table_dark: self.encode(&dark),
            sky: self.encode(&linear(SKY_RGB)),
        }
    }

    /// Row `v`: the pixel span each object (and each shadow) can cover, from its hull
    /// when there is one, else its rectangle. Pixels outside every span see the lit
    /// table (or the sky) and are filled in a tight loop; only the merged covered runs
    /// take the per-pixel path.
    fn render_row(&self, v: usize, camera: &Camera, frame: &FrameConstants, rows: &mut RowSpans, out: &mut Image) {
        let w = camera.width;
        let (vi, y) = (v as i32, v as f32 + 0.5);
        row_spans(&self.rects, &self.hulls, vi, y, self.cull, &mut rows.objects);
        row_spans(&self.shadow_screen, &self.shadow_hulls, vi, y, self.cull, &mut rows.shadows);
        rows.covered.clear();
        rows.covered.extend(
            rows.objects
                .iter()
                .chain(rows.shadows.iter())
                .map(|&(_, a, b)| (a.max(0), b.min(w as i32 - 1)))
                .filter(|&(a, b)| a <= b),
        );
        rows.covered.extend(
            self.robot_rects
                .iter()
                .filter(|r| vi >= r[1] && vi <= r[3])
                .map(|r| (r[0].max(0), r[2].min(w as i32 - 1)))
                .filter(|&(a, b)| a <= b),
        );
        rows.covered.sort_unstable();
        let (mut u, mut next) = (0usize, 0usize);
        while u < w {
            let start = rows.covered.get(next).map_or(w, |&(a, _)| (a as usize).max(u));
            for x in u..start {
                let idx = v * w + x;
                let t = self.rays.table_t[idx];
                let finite = t.is_finite();
                out.rgb[idx] = if finite { frame.table_lit } else { frame.sky };
                out.depth[idx] = if finite { t } else { FAR_DEPTH };
                out.instance[idx] = 0;
            }
            if start >= w {
                break;
            }
            let mut end = rows.covered[next].1 as usize;
            next += 1;
            while let Some(&(a, b)) = rows.covered.get(next) {
                if a as usize > end + 1 {
                    break;
                }
                end = end.max(b as usize);
                next += 1;
            }
            for u in start..=end {
                let idx = v * w + u;
                (out.rgb[idx], out.depth[idx], out.instance[idx]) = self.pixel(u as i32, vi, idx, camera, frame, rows);
            }
            u = end + 1;
        }
    }

    /// One covered pixel: the nearest object whose span holds it, the arm in front of
    /// it, or the table (lit or in shadow) or the sky behind.
    fn pixel(
        &self,
        ui: i32,
        vi: i32,
        idx: usize,
        camera: &Camera,
        frame: &FrameConstants,
        rows: &RowSpans,
    ) -> ([u8; 3], f32, u8) {
        let dir = self.rays.dirs[idx];
        let mut best: Option<(usize, Hit)> = None;
        for &(i, u0, u1) in &rows.objects {
            if ui < u0 || ui > u1 {
                continue;
            }
            let limit = best.map_or(f32::INFINITY, |b| b.1.t);
            if let Some(hit) = self.prepared[i].intersect_from(&self.eye_origins[i], &dir, limit) {
                best = Some((i, hit));
            }
        }
        let table_t = self.rays.table_t[idx];
        let nearest = best.map_or(table_t, |b| b.1.t.min(table_t));
        if let Some((t, rgb)) = self.robot_hit(ui, vi, &camera.eye, &dir, nearest) {
            return (rgb, t, 0);
        }
        match best {
            Some((i, hit)) if hit.t < table_t => {
                let p = camera.eye + dir * hit.t;
                let s = &self.surfaces[i];
                let albedo = if hit.interior { s.albedo * 0.35 } else { s.albedo };
                let c = self.shade(i, &p, &hit.normal, &dir, albedo, s.metal);
                (self.encode(&c), hit.t, self.prepared[i].id)
            }
            _ if table_t.is_finite() => {
                let [px, py] = self.rays.table_xy[idx];
                let l = self.light;
                let shadowed = l.toward.z <= 0.0 || self.table_in_shadow(&rows.shadows, ui, px, py, frame.table_z);
                (if shadowed { frame.table_dark } else { frame.table_lit }, table_t, 0)
            }
            _ => (frame.sky, FAR_DEPTH, 0),
        }
    }

    fn robot_hit(&self, u: i32, v: i32, eye: &V3, dir: &V3, limit: f32) -> Option<(f32, [u8; 3])> {
        let mut best: Option<(f32, V3, usize)> = None;
        for (k, (part, r)) in self.robot.iter().zip(&self.robot_rects).enumerate() {
            if u < r[0] || u > r[2] || v < r[1] || v > r[3] {
                continue;
            }
            let limit = best.map_or(limit, |b| b.0);
            if let Some((t, n)) = part.intersect(eye, dir, limit) {
                best = Some((t, n, k));
            }
        }
        let (t, n, k) = best?;
        let l = self.light;
        let view = -dir / dir.norm();
        let ndl = n.dot(&l.toward).max(0.0);
        let spec = 0.15 * n.dot(&(l.toward + view).normalize()).max(0.0).powi(16);
        let c = linear(self.robot[k].rgb) * (l.ambient + (1.0 - l.ambient) * ndl) + V3::new(spec, spec, spec);
        Some((t, self.encode(&c)))
    }

    #[inline]
    fn encode(&self, c: &V3) -> [u8; 3] {
        [self.gamma.encode(c.x), self.gamma.encode(c.y), self.gamma.encode(c.z)]
    }

    fn prepare(&mut self, scene: &Scene, camera: &Camera) {
        self.prepared.clear();
        self.surfaces.clear();
        self.rects.clear();
        self.shadow_rects.clear();
        self.shadow_screen.clear();
        self.hulls.clear();
        self.shadow_hulls.clear();
        self.eye_origins.clear();
        for o in &scene.objects {
            self.prepare_object(o, scene.domain, camera);
        }
        self.find_casters();
    }

    /// One object's per-frame geometry: its screen and shadow rectangles, its outline's
    /// and its shadow's image hulls, its surface.
    fn prepare_object(&mut self, o: &SceneObject, domain: Domain, camera: &Camera) {
        let p = Prepared::new(o, domain);
        self.eye_origins.push(p.origin(&camera.eye));
        let full = [0, 0, camera.width as i32 - 1, camera.height as i32 - 1];
        self.rects.push(if self.cull { screen_rect(camera, &p.corners()) } else { full });
        let sr = shadow_rect(&p.corners(), &self.light.toward, domain.table_z());
        let tz = domain.table_z();
        let quad = [
            V3::new(sr[0], sr[2], tz),
            V3::new(sr[1], sr[2], tz),
            V3::new(sr[0], sr[3], tz),
            V3::new(sr[1], sr[3], tz),
        ];
        let all_finite = sr.iter().all(|v| v.is_finite());
        self.shadow_screen.push(if self.cull && all_finite { screen_rect(camera, &quad) } else { full });
        self.shadow_rects.push(sr);
        let mut outline = [V3::zeros(); 16];
        let n = p.outline(Some(&camera.eye), &self.light.toward, &mut outline);
        self.hulls.push(image_hull(camera, &outline[..n]));
        // Cast along the light onto the table, the box's corners bound its shadow
        // (an affine projection of a convex box is the hull of its corners'); the
        // camera maps that table region to a convex image region.
        let l = self.light.toward;
        let n = p.outline(None, &l, &mut outline);
        let shadow = (l.z > 1e-6)
            .then(|| {
                for c in outline[..n].iter_mut() {
                    *c -= l * ((c.z - tz) / l.z);
                }
            })
            .and_then(|()| image_hull(camera, &outline[..n]));
        self.shadow_hulls.push(shadow);
        self.prepared.push(p);
        let mut albedo = linear(base_rgb(o.colour));
        let metal = o.material == Material::Metal;
        if metal {
            albedo *= 0.7;
        }
        if o.shape == Shape::Tray {
            albedo = linear(base_rgb(Colour::Gray));
        }
        self.surfaces.push(Surface { albedo, metal });
    }

    fn find_casters(&mut self) {
        // Which objects can shadow which: j can shadow a point of k only if j's bounding
        // sphere meets the cylinder swept from k's bounding sphere toward the light, and
        // on the light's side of it; a convex object never shadows its own lit side.
        // Beyond 64 objects every object counts as a caster (bit 63 stands for the rest).
        let l = self.light.toward;
        let n = self.prepared.len();
        self.casters.clear();
        for k in 0..n {
            let pk = &self.prepared[k];
            let mut mask = 0u64;
            for j in 0..n {
                let pj = &self.prepared[j];
                let d = pj.centre - pk.centre;
                let along = d.dot(&l);
                let across = (d - l * along).norm();
                let reach = pj.bound + pk.bound;
                let may = if j == k { !pk.is_convex() } else { along > -reach && across < reach };
                if may || n > 64 {
                    mask |= 1 << j.min(63);
                }
            }
            self.casters.push(mask);
        }
    }

    /// Whether the table point (x, y, z) is hidden from the light. Scalars first: most
    /// table points lie outside every shadow footprint and need no vector at all.
    #[inline]
    fn table_in_shadow(&self, candidates: &[(usize, i32, i32)], u: i32, x: f32, y: f32, z: f32) -> bool {
        for &(k, u0, u1) in candidates {
            let r = &self.shadow_rects[k];
            if self.cull && (u < u0 || u > u1 || x < r[0] || x > r[1] || y < r[2] || y > r[3]) {
                continue;
            }
            if self.blocks_light(k, &V3::new(x, y, z + 1e-3)) {
                return true;
            }
        }
        false
    }

    /// Whether object `k` lies on the ray from `origin` toward the light.
    #[inline(never)]
    fn blocks_light(&self, k: usize, origin: &V3) -> bool {
        let o = &self.prepared[k];
        let l = &self.light.toward;
        (!self.cull || o.may_hit(origin, l, f32::INFINITY)) && o.intersect(origin, l, f32::INFINITY).is_some()
    }

    /// Whether point `p` of object `own` is hidden from the light. A convex object
    /// cannot shadow its own lit side, so it is not tested against itself.
    fn in_shadow(&self, own: usize, p: &V3, n: &V3) -> bool {
        // Offset along the normal so a surface does not shadow itself; a tray's walls
        // and a bowl's rim still shadow their own insides.
        let origin = p + n * 1e-3;
        let casters = if self.cull { self.casters[own] } else { u64::MAX };
        (0..self.prepared.len()).any(|k| casters & (1 << k.min(63)) != 0 && self.blocks_light(k, &origin))
    }

    fn shade(&self, own: usize, p: &V3, n: &V3, dir: &V3, albedo: V3, metal: bool) -> V3 {
        let l = self.light.toward;
        let ndl = n.dot(&l);
        let lit = ndl > 0.0 && !self.in_shadow(own, p, n);
        let diffuse = if lit { ndl } else { 0.0 };
        let mut c = albedo * (self.light.ambient + (1.0 - self.light.ambient) * diffuse);
        if lit {
            let view = -dir / dir.norm();
            let half = (l + view).normalize();
            let spec = n.dot(&half).max(0.0);
            let s = if metal { 0.8 * spec.powi(32) } else { 0.06 * spec.powi(8) };
            c += V3::new(s, s, s);
        }
        c
    }
}

/// The pixel rectangle [u0, v0, u1, v1] an object's bounding box can cover (the whole
/// image if a corner is behind the camera).
fn screen_rect(camera: &Camera, corners: &[V3]) -> [i32; 4] {
    let full = [0, 0, camera.width as i32 - 1, camera.height as i32 - 1];
    let (mut u0, mut v0, mut u1, mut v1) = (f32::INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::NEG_INFINITY);
    for p in corners {
        let Some((u, v, _)) = camera.project(p) else { return full };
        u0 = u0.min(u);
        v0 = v0.min(v);
        u1 = u1.max(u);
        v1 = v1.max(v);
    }
    // The projection of a convex box is the hull of its projected corners.
    [
        (u0.floor() as i32 - 1).max(0),
        (v0.floor() as i32 - 1).max(0),
        (u1.ceil() as i32 + 1).min(full[2]),
        (v1.ceil() as i32 + 1).min(full[3]),
    ]
}

/// The image hull of world points, if every point is in front of the camera.
fn image_hull(camera: &Camera, points: &[V3]) -> Option<Hull> {
    let mut img = [(0.0f32, 0.0f32); 16];
    let img = &mut img[..points.len()];
    for (o, p) in img.iter_mut().zip(points) {
        let (u, v, _) = camera.project(p)?;
        *o = (u, v);
    }
    Some(Hull::of(img))
}

/// The pixel spans of the objects on row `v` (pixel centres at `y`): from each hull,
/// widened by a pixel either side, else from its rectangle.
fn row_spans(rects: &[[i32; 4]], hulls: &[Option<Hull>], v: i32, y: f32, cull: bool, out: &mut Vec<(usize, i32, i32)>) {
    out.clear();
    for (i, r) in rects.iter().enumerate() {
        if v < r[1] || v > r[3] {
            continue;
        }
        match hulls[i].filter(|_| cull) {
            Some(h) => {
                if let Some((x0, x1)) = h.span(y) {
                    let (u0, u1) = ((x0 - 1.5).floor() as i32, (x1 + 0.5).ceil() as i32);
                    out.push((i, u0.max(r[0]), u1.min(r[2])));
                }
            }
            None => out.push((i, r[0], r[2])),
        }
    }
}

/// The table-plane box [x0, x1, y0, y1] that holds the shadow of an object's bounding
/// box cast along `toward` (the light's direction) onto z = `table_z`, together with the
/// box's own footprint.
fn shadow_rect(corners: &[V3; 8], toward: &V3, table_z: f32) -> [f32; 4] {
    if toward.z <= 1e-6 {
        return [f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY];
    }
    let mut r = [f32::INFINITY, f32::NEG_INFINITY, f32::INFINITY, f32::NEG_INFINITY];
    for p in corners {
        let q = p - toward * ((p.z - table_z) / toward.z);
        r = [r[0].min(q.x).min(p.x), r[1].max(q.x).max(p.x), r[2].min(q.y).min(p.y), r[3].max(q.y).max(p.y)];
    }
    r
}

/// Renders a scene with its domain's camera at a resolution (a convenience for tools).
pub fn render_scene(scene: &Scene, side: usize) -> Image {
    let camera = Camera::for_domain(scene.domain, side, side);
    let mut image = Image::new(side, side);
    Renderer::default().render(scene, &camera, &mut image);
    image
}
