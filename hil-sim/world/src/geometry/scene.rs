//! A table-top scene: the domain it belongs to and its objects, each with attributes,
//! pose and size. Geometry per shape lives in [`crate::geometry::shapes`].

use serde::{Deserialize, Serialize};
use shared::dataset::ObjectRecord;
use shared::{Colour, Material, Shape, Size};

/// Which world a scene belongs to: units, table height, camera and object sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Domain {
    /// The paper's CLEVR-like BlocksWorld: world units (read as metres for depth),
    /// table at z = 0, objects of radius 0.6 / 0.3.
    BlocksWorld,
    /// The robot tasks: metres in the PR2's `base_link` frame, table at
    /// `ROBOT_TABLE_Z`, within the right arm's reach.
    Robot,
}

/// Height of the robot table's top in `base_link` (m).
pub(crate) const ROBOT_TABLE_Z: f32 = 0.72;

impl Domain {
    /// The world a demo set lives in.
    pub fn of_set(kind: shared::dataset::SetKind) -> Domain {
        if kind == shared::dataset::SetKind::Robot { Domain::Robot } else { Domain::BlocksWorld }
    }

    /// Height of the table top.
    pub fn table_z(self) -> f32 {
        match self {
            Domain::BlocksWorld => 0.0,
            Domain::Robot => ROBOT_TABLE_Z,
        }
    }

    /// Dimensions of the containers and cups of this domain.
    pub fn dims(self) -> Dims {
        match self {
            Domain::BlocksWorld => Dims {
                tray_half: 1.1,
                tray_height: 0.3,
                tray_floor: 0.05,
                tray_wall: 0.08,
                cup_half_length: 0.6,
                bowl_radius: 0.9,
            },
            Domain::Robot => Dims {
                tray_half: 0.12,
                tray_height: 0.03,
                tray_floor: 0.006,
                tray_wall: 0.008,
                cup_half_length: 0.05,
                bowl_radius: 0.08,
            },
        }
    }

    /// The radius of an object of a size (BlocksWorld: 0.6 / 0.3 units; robot: 2.5 /
    /// 2.0 cm cubes, 4 cm cups).
    pub fn radius(self, shape: Shape, size: Size) -> f32 {
        match (self, shape) {
            (Domain::BlocksWorld, Shape::Tray) => self.dims().tray_half,
            (Domain::BlocksWorld, _) => match size {
                Size::Large => 0.6,
                Size::Small => 0.3,
            },
            (Domain::Robot, Shape::Tray) => self.dims().tray_half,
            (Domain::Robot, Shape::Cup) => 0.04,
            (Domain::Robot, Shape::Bowl) => self.dims().bowl_radius,
            (Domain::Robot, _) => match size {
                Size::Large => 0.025,
                Size::Small => 0.02,
            },
        }
    }
}

/// Sizes of the compound shapes of a domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dims {
    /// Tray half-width (x and y).
    pub tray_half: f32,
    /// Tray wall height.
    pub tray_height: f32,
    /// Tray floor thickness.
    pub tray_floor: f32,
    /// Tray wall thickness.
    pub tray_wall: f32,
    /// Cup half-length along its axis.
    pub cup_half_length: f32,
    /// Bowl radius (a hemispherical shell, open at the top).
    pub bowl_radius: f32,
}

/// One object of a scene: the record a frames file stores is the world's object
/// itself (centre: for a tray the centre of its footprint at half wall height, for a
/// bowl the centre of its rim circle; radius: half-width in x and y; facing: a cup's
/// opening, +z upright).
pub type SceneObject = ObjectRecord;

impl Scene {
    /// The scene a recorded frame shows.
    pub fn of_records(domain: Domain, objects: &[ObjectRecord]) -> Scene {
        Scene { domain, objects: objects.to_vec() }
    }
}

/// An object of a domain, at rest on the table at (x, y).
#[allow(clippy::too_many_arguments)]
pub fn placed(
    domain: Domain,
    id: u8,
    shape: Shape,
    colour: Colour,
    size: Size,
    material: Material,
    x: f32,
    y: f32,
) -> SceneObject {
    let mut o = SceneObject {
        id,
        shape,
        colour,
        size,
        material,
        centre: [x, y, 0.0],
        radius: domain.radius(shape, size),
        yaw: 0.0,
        facing: [0.0, 0.0, 1.0],
    };
    o.centre[2] = domain.table_z() + o.below_centre(domain);
    o
}

/// What the world knows of an object's geometry beyond its record.
pub trait Geometry {
    /// Distance from the centre down to the object's lowest point.
    fn below_centre(&self, domain: Domain) -> f32;
    /// Distance from the centre up to the surface something resting on it sits on.
    fn top_above_centre(&self, domain: Domain) -> f32;
    /// Lowest z of the object.
    fn bottom(&self, domain: Domain) -> f32;
    /// Radius of a sphere around the centre that holds the whole object.
    fn bounding_radius(&self, domain: Domain) -> f32;
    /// Is this a container (something goes in it)?
    fn is_container(&self) -> bool;
}

impl Geometry for SceneObject {
    fn below_centre(&self, domain: Domain) -> f32 {
        let d = domain.dims();
        match self.shape {
            Shape::Cube | Shape::Sphere | Shape::Cylinder => self.radius,
            Shape::Tray => d.tray_height / 2.0,
            Shape::Bowl => self.radius,
            Shape::Cup => {
                // The lowest point of a capped cylinder along axis a, radius r, half-length h.
                let az = self.facing[2].abs();
                d.cup_half_length * az + self.radius * (1.0 - az * az).max(0.0).sqrt()
            }
        }
    }

    fn top_above_centre(&self, domain: Domain) -> f32 {
        let d = domain.dims();
        match self.shape {
            // A tray holds things on its floor, not on its rim.
            Shape::Tray => -d.tray_height / 2.0 + d.tray_floor,
            Shape::Bowl => 0.0,
            _ => self.below_centre(domain),
        }
    }

    fn bottom(&self, domain: Domain) -> f32 {
        self.centre[2] - self.below_centre(domain)
    }

    fn bounding_radius(&self, domain: Domain) -> f32 {
        let d = domain.dims();
        match self.shape {
            Shape::Cube => self.radius * 3f32.sqrt(),
            Shape::Sphere => self.radius,
            Shape::Cylinder => self.radius * 2f32.sqrt(),
            Shape::Tray => (2.0 * self.radius * self.radius + d.tray_height * d.tray_height / 4.0).sqrt(),
            Shape::Cup => (self.radius * self.radius + d.cup_half_length * d.cup_half_length).sqrt(),
            Shape::Bowl => self.radius,
        }
    }

    fn is_container(&self) -> bool {
        self.shape.is_container()
    }
}

/// A scene: its domain and objects (ids 1..=n in order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The domain.
    pub domain: Domain,
    /// The objects.
    pub objects: Vec<SceneObject>,
}

impl Scene {
    /// The object with an instance id.
    pub fn object(&self, id: u8) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.id == id)
    }
}
