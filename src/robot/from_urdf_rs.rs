//! A robot given as a `urdf_rs::Robot` (the type k, urdf-viz, rapier3d-urdf
//! and bevy_urdf work with), for a model built or converted in code.
//!
//! urdf-rs fills in defaults where a file leaves an element out: a missing
//! `<limit>` becomes lower = upper = 0 (or infinite bounds in URDF 1.2), a
//! missing `<inertial>` a zero mass and inertia, a missing `<axis>` x. This
//! reader takes those defaults for what they are ("no limit", "no
//! inertial") and then applies the same checks and the same compile step
//! as the strict file reader, so the two paths give one description or the
//! same refusals. Errors carry no line numbers (urdf-rs keeps none); they
//! name the element.

use std::collections::HashSet;
use std::path::Path;

use super::desc::RobotDesc;
use super::urdf::{
    self, Geometry, Inertial, Joint, JointKind, Link, Origin, Shape, Urdf, UrdfError,
};

impl RobotDesc {
    /// The description of `robot`, with terrasim's data (tyre, motor,
    /// drive, wheels, pivots, casters) from `extension`, the text of a
    /// `<terrasim>...</terrasim>` element as a URDF file would hold it.
    /// `origin` names the robot in errors and anchors relative mesh paths.
    pub fn from_urdf_rs(
        robot: &urdf_rs::Robot,
        extension: &str,
        origin: &Path,
    ) -> Result<Self, UrdfError> {
        let u = to_urdf(robot, extension, origin)?;
        Self::from_urdf(&u)
    }
}

fn err(origin: &Path, element: impl Into<String>, message: impl Into<String>) -> UrdfError {
    UrdfError {
        file: origin.to_path_buf(),
        line: 0,
        element: element.into(),
        message: message.into(),
    }
}

/// The strict reader's form of a urdf-rs robot, checked as a file would be.
fn to_urdf(robot: &urdf_rs::Robot, extension: &str, origin: &Path) -> Result<Urdf, UrdfError> {
    if robot.links.is_empty() {
        return Err(err(origin, "robot", "no <link> elements"));
    }
    let mut names = HashSet::new();
    let mut links = Vec::new();
    for l in &robot.links {
        let what = format!("link '{}'", l.name);
        if !names.insert(l.name.as_str()) {
            return Err(err(origin, &what, "duplicate link name"));
        }
        links.push(link(l, &what, origin)?);
    }
    let mut joint_names = HashSet::new();
    let mut joints = Vec::new();
    for j in &robot.joints {
        let what = format!("joint '{}'", j.name);
        if !joint_names.insert(j.name.as_str()) {
            return Err(err(origin, &what, "duplicate joint name"));
        }
        for (tag, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !names.contains(l.as_str()) {
                return Err(err(
                    origin,
                    format!("{what} > {tag}"),
                    format!("names link '{l}', which does not exist"),
                ));
            }
        }
        joints.push(joint(j, &what, origin)?);
    }
    Ok(Urdf {
        file: origin.to_path_buf(),
        name: robot.name.clone(),
        links,
        joints,
        extension: Some(urdf::parse_extension(extension, origin)?),
    })
}

fn pose(p: &urdf_rs::Pose) -> Origin {
    Origin {
        xyz: *p.xyz,
        rpy: *p.rpy,
    }
}

fn link(l: &urdf_rs::Link, what: &str, origin: &Path) -> Result<Link, UrdfError> {
    let i = &l.inertial;
    let m = &i.inertia;
    let inertia = [m.ixx, m.ixy, m.ixz, m.iyy, m.iyz, m.izz];
    // urdf-rs gives a link without <inertial> zero mass and inertia.
    let inertial = if i.mass.value == 0.0 && inertia.iter().all(|v| *v == 0.0) {
        None
    } else {
        let w = format!("{what} > inertial");
        if let Some(message) = urdf::mass_problem(i.mass.value) {
            return Err(err(origin, format!("{w} > mass"), message));
        }
        if let Some(message) = urdf::inertia_problem(&inertia) {
            return Err(err(origin, format!("{w} > inertia"), message));
        }
        Some(Inertial {
            origin: pose(&i.origin),
            mass: i.mass.value,
            inertia,
        })
    };
    let shape = |o: &urdf_rs::Pose, g: &urdf_rs::Geometry, part: &str| {
        Ok(Shape {
            origin: pose(o),
            geometry: geometry(g, &format!("{what} > {part} > geometry"), origin)?,
        })
    };
    Ok(Link {
        name: l.name.clone(),
        line: 0,
        inertial,
        collisions: l
            .collision
            .iter()
            .map(|c| shape(&c.origin, &c.geometry, "collision"))
            .collect::<Result<_, UrdfError>>()?,
        visuals: l
            .visual
            .iter()
            .map(|v| shape(&v.origin, &v.geometry, "visual"))
            .collect::<Result<_, UrdfError>>()?,
    })
}

fn geometry(g: &urdf_rs::Geometry, what: &str, origin: &Path) -> Result<Geometry, UrdfError> {
    let positive = |v: f64, tag: &str, name: &str| {
        if v > 0.0 && v.is_finite() {
            Ok(v)
        } else {
            Err(err(
                origin,
                format!("{what} > {tag}"),
                format!("{name} must be positive, got {v}"),
            ))
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            for v in size.iter() {
                positive(*v, "box", "size")?;
            }
            Geometry::Box(**size)
        }
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: positive(*radius, "cylinder", "radius")?,
            length: positive(*length, "cylinder", "length")?,
        },
        urdf_rs::Geometry::Sphere { radius } => {
            Geometry::Sphere(positive(*radius, "sphere", "radius")?)
        }
        urdf_rs::Geometry::Mesh { filename, scale } => Geometry::Mesh {
            path: urdf::resolve_mesh(filename, origin)
                .map_err(|m| err(origin, format!("{what} > mesh"), m))?,
            scale: scale.as_ref().map_or([1.0; 3], |s| **s),
        },
        urdf_rs::Geometry::Capsule { .. } => {
            return Err(err(
                origin,
                what,
                "unsupported geometry <capsule>; expected box, cylinder, sphere or mesh",
            ));
        }
    })
}

fn joint(j: &urdf_rs::Joint, what: &str, origin: &Path) -> Result<Joint, UrdfError> {
    use urdf_rs::JointType as T;
    let kind = match j.joint_type {
        T::Fixed => JointKind::Fixed,
        T::Continuous => JointKind::Continuous,
        T::Revolute => JointKind::Revolute,
        T::Prismatic => JointKind::Prismatic,
        T::Floating => JointKind::Floating,
        T::Planar => JointKind::Planar,
        T::Spherical => {
            return Err(err(
                origin,
                what,
                "unknown joint type `spherical`; expected fixed, continuous, revolute, prismatic, floating or planar",
            ));
        }
    };
    let axis =
        urdf::unit_axis(*j.axis.xyz, kind).map_err(|m| err(origin, format!("{what} > axis"), m))?;
    // urdf-rs's defaults for a missing <limit>: zeros (URDF < 1.2) or
    // infinite bounds (1.2). Neither is a limit a pivot can have.
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    let limits =
        (lo.is_finite() && hi.is_finite() && !(lo == 0.0 && hi == 0.0)).then_some([lo, hi]);
    let damping = j.dynamics.as_ref().map_or(0.0, |d| d.damping);
    if damping < 0.0 || damping.is_nan() {
        return Err(err(
            origin,
            format!("{what} > dynamics"),
            format!("damping must be >= 0, got {damping}"),
        ));
    }
    Ok(Joint {
        name: j.name.clone(),
        line: 0,
        kind,
        parent: j.parent.link.clone(),
        child: j.child.link.clone(),
        origin: pose(&j.origin),
        axis,
        limits,
        damping,
    })
}
