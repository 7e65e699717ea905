//! From a parsed URDF to a robot description terrasim can simulate: rigid
//! bodies (links merged over fixed joints), the passive pivot joints between
//! them, the wheels (spin degrees of freedom carried by a body), casters, and
//! the tyre / drivetrain data of the `<terrasim>` extension element.
//!
//! A wheel is not a rapier body: its mass and inertia are lumped into the
//! body that carries it, and terrasim integrates its spin itself (see
//! `force::wheel` and `drive::Spin`). That keeps an axle exactly aligned, lets the wheel-speed
//! loop be implicit, and costs rapier two bodies per 4WD robot instead of six.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rapier3d::glamx::{DMat3, DQuat, DVec3, EulerRot};

use super::urdf::{ExtElement, Geometry, JointKind, Origin, Shape, Urdf, UrdfError};

/// f64 rigid transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Rotation.
    pub rot: DQuat,
    /// Translation, m.
    pub pos: DVec3,
}

impl Frame {
    /// Identity.
    pub const IDENTITY: Frame = Frame {
        rot: DQuat::IDENTITY,
        pos: DVec3::ZERO,
    };

    /// From a URDF origin (rpy = fixed-axis roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r)).
    pub fn from_origin(o: &Origin) -> Self {
        Self {
            rot: DQuat::from_euler(EulerRot::ZYX, o.rpy[2], o.rpy[1], o.rpy[0]),
            pos: DVec3::from_array(o.xyz),
        }
    }

    /// Composition self * other.
    pub fn mul(&self, o: &Frame) -> Frame {
        Frame {
            rot: self.rot * o.rot,
            pos: self.pos + self.rot * o.pos,
        }
    }
}

/// A shape placed in its body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyShape {
    /// Link the shape came from.
    pub link: String,
    /// Placement in the body frame.
    pub frame: Frame,
    /// Geometry.
    pub geometry: Geometry,
}

/// One rigid body of the robot (one or more links joined by fixed joints,
/// plus the wheels it carries).
#[derive(Clone, Debug, PartialEq)]
pub struct BodyDesc {
    /// Name of its root link.
    pub name: String,
    /// Pose of the body frame in the robot's root frame at zero joint angles.
    pub frame: Frame,
    /// Mass including carried wheels, kg.
    pub mass: f64,
    /// Centre of mass in the body frame, m.
    pub com: DVec3,
    /// Inertia about the CoM in body axes, kg m^2.
    pub inertia: DMat3,
    /// Collision shapes (chassis parts; wheels and casters are listed separately).
    pub collisions: Vec<BodyShape>,
    /// Visual shapes of all its links, wheels included.
    pub visuals: Vec<BodyShape>,
}

/// A passive revolute joint between two bodies (the rear pivot).
#[derive(Clone, Debug, PartialEq)]
pub struct PivotDesc {
    /// Joint name.
    pub name: String,
    /// Index of the parent body.
    pub parent: usize,
    /// Index of the child body.
    pub child: usize,
    /// Joint frame in the parent body frame (the child body frame coincides with it at q = 0).
    pub frame: Frame,
    /// Unit axis in the joint frame.
    pub axis: DVec3,
    /// Limits [lower, upper], rad.
    pub limits: [f64; 2],
    /// Viscous damping, N m s/rad.
    pub damping: f64,
}

/// A wheel: a spin degree of freedom on its carrier body.
#[derive(Clone, Debug, PartialEq)]
pub struct WheelDesc {
    /// Joint name.
    pub joint: String,
    /// Wheel link name.
    pub link: String,
    /// Index of the carrying body.
    pub body: usize,
    /// Wheel centre in the carrier frame, m.
    pub centre: DVec3,
    /// Unit spin axis in the carrier frame (positive spin drives the robot forward).
    pub axis: DVec3,
    /// Radius, m.
    pub radius: f64,
    /// Width, m.
    pub width: f64,
    /// Spin inertia about the axle (wheel plus reflected motor), kg m^2.
    pub spin_inertia: f64,
    /// Whether a motor drives it.
    pub driven: bool,
}

/// A ball caster: rolls freely in every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct CasterDesc {
    /// Link name.
    pub link: String,
    /// Carrying body.
    pub body: usize,
    /// Ball centre in the carrier frame, m.
    pub centre: DVec3,
    /// Ball radius, m.
    pub radius: f64,
    /// Rolling-resistance coefficient (-).
    pub rolling_resistance: f64,
}

/// Tyre data of the robot's wheels (the `<tyre>` extension element).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TyreData {
    /// Radial stiffness, N/m.
    pub radial_stiffness: f64,
    /// Radial damping, N s/m.
    pub radial_damping: f64,
    /// Longitudinal relaxation length, m.
    pub relaxation_length: f64,
    /// Lateral relaxation length, m.
    pub lateral_relaxation_length: f64,
    /// Rolling-resistance coefficient of the tyre (-), on any ground: a
    /// Coulomb torque coefficient x load x radius on the spin.
    pub rolling_resistance: f64,
    /// Low-speed damping of the tyre deflection, N s/m (fades out by `low_speed`).
    pub low_speed_damping: f64,
    /// Speed below which the low-speed damping acts, m/s.
    pub low_speed: f64,
    /// Speed floor of the slip lag's rate, m/s (keeps it finite at rest).
    pub slip_speed_floor: f64,
    /// Speed over which the direction of travel builds up from rest (tanh
    /// of the mean hub and rim speed; it weights the soil's
    /// direction-dependent shear and smooths the caster's drag), m/s.
    pub rolling_speed: f64,
    /// Lateral slices sampled across the wheel width.
    pub slices: usize,
}

/// Motor and drivetrain data (the `<motor>` and `<drive>` extension elements).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DriveData {
    /// Torque at zero wheel speed on the motor's full-voltage line, N m (at the wheel).
    pub stall_torque: f64,
    /// Wheel speed where the full-voltage line reaches zero torque, rad/s.
    pub no_load_speed: f64,
    /// Current (torque) limit at the wheel, N m.
    pub torque_limit: f64,
    /// Viscous drivetrain damping b, N m s/rad.
    pub viscous_damping: f64,
    /// Yaw damping Mres of the paper's eq. 3, N m s/rad.
    pub yaw_damping: f64,
    /// The robot's own wheel-speed loop (`<speed_loop kp ki/>`, optional):
    /// what speed targets set from code or a ROS command are tracked with.
    pub speed_loop: Option<SpeedLoop>,
}

/// A PI wheel-speed loop, torque capped at the motor's limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedLoop {
    /// Proportional gain, N m s/rad.
    pub kp: f64,
    /// Integral gain, N m/rad.
    pub ki: f64,
}

/// Everything terrasim needs to simulate a robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDesc {
    /// The URDF file.
    pub file: PathBuf,
    /// Robot name.
    pub name: String,
    /// Bodies; index 0 is the root (chassis).
    pub bodies: Vec<BodyDesc>,
    /// Passive pivots.
    pub pivots: Vec<PivotDesc>,
    /// Wheels.
    pub wheels: Vec<WheelDesc>,
    /// Casters.
    pub casters: Vec<CasterDesc>,
    /// Tyre data.
    pub tyre: TyreData,
    /// Drive data.
    pub drive: DriveData,
}

impl RobotDesc {
    /// Read and validate a robot URDF.
    pub fn load(path: &Path) -> Result<Self, UrdfError> {
        let u = super::urdf::read(path)?;
        Self::from_urdf(&u)
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }

    /// The load on each ground contact (wheels and casters) with the weight
    /// shared evenly, N: the nominal load the tyre and soil laws are sized
    /// for (24.5 N for robot.urdf).
    pub fn static_contact_load(&self) -> f64 {
        let contacts = (self.wheels.len() + self.casters.len()).max(1) as f64;
        self.total_mass() * crate::GRAVITY / contacts
    }

    /// Whole-robot CoM in the root frame at zero joint angles, m.
    pub fn total_com(&self) -> DVec3 {
        self.bodies
            .iter()
            .map(|b| b.mass * (b.frame.pos + b.frame.rot * b.com))
            .sum::<DVec3>()
            / self.total_mass()
    }

    /// Whole-robot inertia about its CoM in root axes, kg m^2.
    pub fn total_inertia(&self) -> DMat3 {
        let c = self.total_com();
        self.bodies
            .iter()
            .map(|b| {
                let r = DMat3::from_quat(b.frame.rot);
                shift(
                    r * b.inertia * r.transpose(),
                    b.mass,
                    b.frame.pos + b.frame.rot * b.com - c,
                )
            })
            .fold(DMat3::ZERO, |a, m| a + m)
    }

    /// Build from a parsed URDF.
    pub fn from_urdf(u: &Urdf) -> Result<Self, UrdfError> {
        Builder::new(u)?.build()
    }
}

/// Parallel-axis shift of an inertia tensor by offset d.
fn shift(i: DMat3, m: f64, d: DVec3) -> DMat3 {
    i + m * (DMat3::from_diagonal(DVec3::splat(d.length_squared())) - outer(d, d))
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

struct Builder<'a> {
    u: &'a Urdf,
    link_idx: HashMap<&'a str, usize>,
    parent_joint: Vec<Option<usize>>,
    ext: Ext<'a>,
}

struct Ext<'a> {
    file: &'a Path,
    elems: Option<&'a [ExtElement]>,
}

impl<'a> Ext<'a> {
    fn err(&self, line: u32, element: &str, message: impl Into<String>) -> UrdfError {
        UrdfError {
            file: self.file.to_path_buf(),
            line,
            element: element.into(),
            message: message.into(),
        }
    }

    fn all(&self, tag: &str) -> Vec<&'a ExtElement> {
        self.elems
            .map(|e| e.iter().filter(|x| x.tag == tag).collect())
            .unwrap_or_default()
    }

    fn one(&self, tag: &str) -> Result<&'a ExtElement, UrdfError> {
        let Some(elems) = self.elems else {
            return Err(self.err(
                0,
                "robot",
                format!("no <terrasim> extension element; terrasim needs <terrasim><{tag} .../></terrasim> (see robot.urdf for the format)"),
            ));
        };
        let v: Vec<_> = elems.iter().filter(|x| x.tag == tag).collect();
        match v.as_slice() {
            [one] => Ok(one),
            [] => Err(self.err(0, "terrasim", format!("missing <{tag}> element"))),
            [_, second, ..] => {
                Err(self.err(second.line, &format!("terrasim > {tag}"), "appears twice"))
            }
        }
    }

    fn num(
        &self,
        e: &ExtElement,
        attr: &str,
        check: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64, UrdfError> {
        let what = format!("terrasim > {}", e.tag);
        let s = e.attrs.get(attr).ok_or_else(|| {
            self.err(
                e.line,
                &what,
                format!("missing attribute `{attr}` ({expected})"),
            )
        })?;
        match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && check(v) => Ok(v),
            _ => Err(self.err(
                e.line,
                &what,
                format!("attribute `{attr}`: expected {expected}, got `{s}`"),
            )),
        }
    }
}

fn positive(v: f64) -> bool {
    v > 0.0
}

fn non_negative(v: f64) -> bool {
    v >= 0.0
}

impl<'a> Builder<'a> {
    fn new(u: &'a Urdf) -> Result<Self, UrdfError> {
        let link_idx: HashMap<&str, usize> = u
            .links
            .iter()
            .enumerate()
            .map(|(k, l)| (l.name.as_str(), k))
            .collect();
        let mut parent_joint = vec![None; u.links.len()];
        for (k, j) in u.joints.iter().enumerate() {
            let c = link_idx[j.child.as_str()];
            if let Some(other) = parent_joint[c] {
                let o: &super::urdf::Joint = &u.joints[other];
                return Err(UrdfError {
                    file: u.file.clone(),
                    line: j.line,
                    element: format!("joint '{}'", j.name),
                    message: format!(
                        "link '{}' already has parent joint '{}' (line {}): a joint loop or a link with two parents",
                        j.child, o.name, o.line
                    ),
                });
            }
            parent_joint[c] = Some(k);
        }
        // Walk up from every link until a link already known to reach the
        // root (each link is walked over once: linear in the links); a walk
        // longer than the link count is a loop.
        let mut reaches_root = vec![false; u.links.len()];
        for (k, l) in u.links.iter().enumerate() {
            let mut cur = k;
            let mut steps = 0;
            let mut path = Vec::new();
            while let Some(j) = parent_joint[cur] {
                if reaches_root[cur] {
                    break;
                }
                path.push(cur);
                cur = link_idx[u.joints[j].parent.as_str()];
                steps += 1;
                if steps > u.links.len() {
                    let jj = &u.joints[j];
                    return Err(UrdfError {
                        file: u.file.clone(),
                        line: jj.line,
                        element: format!("joint '{}'", jj.name),
                        message: format!("joint loop: link '{}' is its own ancestor", l.name),
                    });
                }
            }
            for p in path {
                reaches_root[p] = true;
            }
        }
        let roots: Vec<_> = (0..u.links.len())
            .filter(|&k| parent_joint[k].is_none())
            .collect();
        if roots.len() != 1 {
            let names: Vec<_> = roots.iter().map(|&k| u.links[k].name.as_str()).collect();
            return Err(UrdfError {
                file: u.file.clone(),
                line: u.links[roots[1]].line,
                element: format!("link '{}'", names[1]),
                message: format!(
                    "the links do not form one tree: {} roots ({})",
                    names.len(),
                    names.join(", ")
                ),
            });
        }
        Ok(Self {
            u,
            link_idx,
            parent_joint,
            ext: Ext {
                file: &u.file,
                elems: u.extension.as_deref(),
            },
        })
    }

    fn joint_err(&self, j: &super::urdf::Joint, message: impl Into<String>) -> UrdfError {
        UrdfError {
            file: self.u.file.clone(),
            line: j.line,
            element: format!("joint '{}'", j.name),
            message: message.into(),
        }
    }

    fn joint_named(
        &self,
        name: &str,
        line: u32,
        elem: &str,
    ) -> Result<&'a super::urdf::Joint, UrdfError> {
        self.u
            .joints
            .iter()
            .find(|j| j.name == name)
            .ok_or_else(|| {
                self.ext.err(
                    line,
                    elem,
                    format!("names joint '{name}', which does not exist in the URDF"),
                )
            })
    }

    fn build(self) -> Result<RobotDesc, UrdfError> {
        let u = self.u;
        let wheel_joints = self.wheel_joints()?;
        let pivot_joints = self.pivot_joints()?;
        let casters = self.ext.all("caster");
        let caster_links: Vec<&str> = casters
            .iter()
            .filter_map(|e| e.attrs.get("link").map(String::as_str))
            .collect();
        self.check_other_joints(&wheel_joints, &pivot_joints)?;
        let tree = Tree::new(&self, &pivot_joints);
        let mut wheel_links: Vec<&str> =
            wheel_joints.iter().map(|(j, _)| j.child.as_str()).collect();
        wheel_links.extend(&caster_links);
        let bodies = self.bodies(&tree, &pivot_joints, &wheel_links)?;
        let wheels = wheel_joints
            .iter()
            .map(|(j, driven)| self.wheel(&tree, j, *driven))
            .collect::<Result<Vec<_>, _>>()?;
        let casters = casters
            .iter()
            .map(|e| self.caster(&tree, e))
            .collect::<Result<Vec<_>, _>>()?;
        let pivots = pivot_joints
            .iter()
            .enumerate()
            .map(|(k, p)| PivotDesc {
                name: p.name.clone(),
                parent: tree.body_of(self.link_idx[p.parent.as_str()]),
                child: k + 1,
                frame: tree
                    .frame_in_body(self.link_idx[p.parent.as_str()])
                    .mul(&Frame::from_origin(&p.origin)),
                axis: DVec3::from_array(p.axis),
                limits: p.limits.expect("checked"),
                damping: p.damping,
            })
            .collect();
        Ok(RobotDesc {
            file: u.file.clone(),
            name: u.name.clone(),
            bodies,
            pivots,
            wheels,
            casters,
            tyre: self.tyre()?,
            drive: self.drive()?,
        })
    }

    /// The wheel joints and whether each is driven: from the extension's
    /// `<wheel>` elements, or by convention every continuous joint whose
    /// child has a cylinder collision (driven).
    fn wheel_joints(&self) -> Result<Vec<(&'a super::urdf::Joint, bool)>, UrdfError> {
        let u = self.u;
        let wheel_elems = self.ext.all("wheel");
        let mut wheel_joints: Vec<(&super::urdf::Joint, bool)> = Vec::new();
        if self.ext.elems.is_some() {
            for e in &wheel_elems {
                let jn = e.attrs.get("joint").ok_or_else(|| {
                    self.ext
                        .err(e.line, "terrasim > wheel", "missing attribute `joint`")
                })?;
                let j = self.joint_named(jn, e.line, "terrasim > wheel")?;
                if j.kind != JointKind::Continuous {
                    return Err(self.joint_err(j, "a wheel joint must be of type continuous"));
                }
                let driven = match e.attrs.get("driven").map(String::as_str) {
                    Some("true") => true,
                    Some("false") => false,
                    other => {
                        return Err(self.ext.err(
                            e.line,
                            "terrasim > wheel",
                            format!("attribute `driven`: expected true or false, got {other:?}"),
                        ));
                    }
                };
                wheel_joints.push((j, driven));
            }
        } else {
            // Convention without the extension: a continuous joint whose child
            // link has a cylinder collision is a driven wheel.
            let has_cylinder = |l: &str| {
                self.link_idx.get(l).map(|&k| &u.links[k]).is_some_and(|x| {
                    x.collisions
                        .iter()
                        .any(|s| matches!(s.geometry, Geometry::Cylinder { .. }))
                })
            };
            wheel_joints = u
                .joints
                .iter()
                .filter(|j| j.kind == JointKind::Continuous && has_cylinder(&j.child))
                .map(|j| (j, true))
                .collect();
        }
        if wheel_joints.is_empty() {
            return Err(self.ext.err(
                0,
                "robot",
                "no wheel joints: declare <terrasim><wheel joint=.../> or use continuous joints",
            ));
        }
        Ok(wheel_joints)
    }

    /// The pivot joints: from the extension's `<pivot>` elements, or by
    /// convention a revolute joint named rear_pivot; each revolute with both limits.
    fn pivot_joints(&self) -> Result<Vec<&'a super::urdf::Joint>, UrdfError> {
        let u = self.u;
        let mut pivot_joints = Vec::new();
        if self.ext.elems.is_some() {
            for e in self.ext.all("pivot") {
                let jn = e.attrs.get("joint").ok_or_else(|| {
                    self.ext
                        .err(e.line, "terrasim > pivot", "missing attribute `joint`")
                })?;
                pivot_joints.push(self.joint_named(jn, e.line, "terrasim > pivot")?);
            }
        } else {
            pivot_joints.extend(u.joints.iter().filter(|j| j.name == "rear_pivot"));
        }
        for p in &pivot_joints {
            if p.kind != JointKind::Revolute {
                return Err(self.joint_err(p, "a pivot must be a revolute joint"));
            }
            match p.limits {
                None => return Err(self.joint_err(p, "the pivot has no <limit lower=... upper=...>; a passive pivot needs both limits")),
                Some([lo, hi]) if lo > hi => {
                    return Err(self.joint_err(p, format!("limit lower ({lo}) > upper ({hi})")));
                }
                _ => {}
            }
        }
        Ok(pivot_joints)
    }

    /// Every joint that is neither a wheel nor a pivot must be fixed.
    fn check_other_joints(
        &self,
        wheel_joints: &[(&super::urdf::Joint, bool)],
        pivot_joints: &[&super::urdf::Joint],
    ) -> Result<(), UrdfError> {
        let u = self.u;
        for j in &u.joints {
            let is_wheel = wheel_joints.iter().any(|(w, _)| w.name == j.name);
            let is_pivot = pivot_joints.iter().any(|p| p.name == j.name);
            if is_wheel || is_pivot || j.kind == JointKind::Fixed {
                continue;
            }
            let why = match j.kind {
                JointKind::Revolute => {
                    "a revolute joint that is neither a declared pivot nor a wheel (terrasim robots are skid-steered: steering hinges such as Ackermann knuckles are not supported)"
                }
                JointKind::Continuous => "a continuous joint that is not a declared wheel",
                _ => {
                    "a joint type terrasim robots do not support (only fixed, wheel and pivot joints)"
                }
            };
            return Err(self.joint_err(j, why));
        }

        Ok(())
    }

    /// The rigid bodies (the root and each pivot's child): their frames in
    /// the root frame, mass properties and shapes; the links in
    /// `wheel_links` (wheels and casters) carry no chassis collision.
    fn bodies(
        &self,
        tree: &Tree,
        pivot_joints: &[&super::urdf::Joint],
        wheel_links: &[&str],
    ) -> Result<Vec<BodyDesc>, UrdfError> {
        let u = self.u;
        let mut bodies: Vec<BodyDesc> = tree
            .body_links
            .iter()
            .map(|&b| BodyDesc {
                name: u.links[b].name.clone(),
                frame: Frame::IDENTITY,
                mass: 0.0,
                com: DVec3::ZERO,
                inertia: DMat3::ZERO,
                collisions: Vec::new(),
                visuals: Vec::new(),
            })
            .collect();
        // Body frames in the root frame.
        for (k, p) in pivot_joints.iter().enumerate() {
            let parent_body = tree.body_of(self.link_idx[p.parent.as_str()]);
            let pf = tree
                .frame_in_body(self.link_idx[p.parent.as_str()])
                .mul(&Frame::from_origin(&p.origin));
            bodies[k + 1].frame = bodies[parent_body].frame.mul(&pf);
        }
        // Mass properties: accumulate first moments, then inertia about the body CoM.
        let mut parts: Vec<Vec<(f64, DVec3, DMat3)>> = vec![Vec::new(); bodies.len()];
        for (k, l) in u.links.iter().enumerate() {
            let b = tree.body_of(k);
            let f = tree.frame_in_body(k);
            if let Some(i) = &l.inertial {
                let fi = f.mul(&Frame::from_origin(&i.origin));
                let [ixx, ixy, ixz, iyy, iyz, izz] = i.inertia;
                let local = DMat3::from_cols(
                    DVec3::new(ixx, ixy, ixz),
                    DVec3::new(ixy, iyy, iyz),
                    DVec3::new(ixz, iyz, izz),
                );
                let r = DMat3::from_quat(fi.rot);
                parts[b].push((i.mass, fi.pos, r * local * r.transpose()));
            }
            let is_wheel = wheel_links.contains(&l.name.as_str());
            for s in &l.collisions {
                if !is_wheel {
                    if let Geometry::Mesh { path, .. } = &s.geometry {
                        return Err(UrdfError {
                            file: u.file.clone(),
                            line: l.line,
                            element: format!("link '{}' > collision", l.name),
                            message: format!(
                                "mesh collision geometry ({}) is not supported for chassis contact; use box, cylinder or sphere",
                                path.display()
                            ),
                        });
                    }
                    bodies[b].collisions.push(placed(l.name.as_str(), &f, s));
                }
            }
            for s in &l.visuals {
                bodies[b].visuals.push(placed(l.name.as_str(), &f, s));
            }
        }
        for (b, ps) in parts.iter().enumerate() {
            let m: f64 = ps.iter().map(|p| p.0).sum();
            if m <= 0.0 {
                return Err(UrdfError {
                    file: u.file.clone(),
                    line: u.links[tree.body_links[b]].line,
                    element: format!("link '{}'", bodies[b].name),
                    message: "this rigid body has no mass: give its links an <inertial> with positive mass".into(),
                });
            }
            let com = ps.iter().map(|p| p.0 * p.1).sum::<DVec3>() / m;
            let inertia = ps
                .iter()
                .fold(DMat3::ZERO, |a, p| a + shift(p.2, p.0, p.1 - com));
            bodies[b].mass = m;
            bodies[b].com = com;
            bodies[b].inertia = inertia;
        }

        Ok(bodies)
    }

    /// The wheel of joint `j`: its centre and axle (pointing left) in its
    /// body, radius and width from its cylinder, spin inertia about the axle.
    fn wheel(
        &self,
        tree: &Tree,
        j: &super::urdf::Joint,
        driven: bool,
    ) -> Result<WheelDesc, UrdfError> {
        let u = self.u;
        let l = self.link_idx[j.child.as_str()];
        let link = &u.links[l];
        let f = tree.frame_in_body(l);
        let axis = (f.rot * DVec3::from_array(j.axis)).normalize();
        // Spin is measured about the axle direction that points to the
        // robot's left, so positive spin and torque drive forward on both sides.
        let axis = if axis.y < 0.0 { -axis } else { axis };
        let cyl = link.collisions.iter().find_map(|s| match s.geometry {
            Geometry::Cylinder { radius, length } => Some((s, radius, length)),
            _ => None,
        });
        let Some((shape, radius, width)) = cyl else {
            let why = if link
                .collisions
                .iter()
                .any(|s| matches!(s.geometry, Geometry::Mesh { .. }))
            {
                "its collision is only a mesh; terrasim's tyre contact needs a <cylinder radius length> collision"
            } else {
                "it has no <cylinder> collision giving its radius and width"
            };
            return Err(UrdfError {
                file: u.file.clone(),
                line: link.line,
                element: format!("link '{}'", link.name),
                message: format!("wheel of joint '{}': {why}", j.name),
            });
        };
        let cyl_axis = f.rot * Frame::from_origin(&shape.origin).rot * DVec3::Z;
        if cyl_axis.dot(axis).abs() < 0.999 {
            return Err(self.joint_err(
                j,
                format!(
                    "the wheel cylinder of link '{}' is not aligned with the joint axis",
                    link.name
                ),
            ));
        }
        let Some(inr) = &link.inertial else {
            return Err(UrdfError {
                file: u.file.clone(),
                line: link.line,
                element: format!("link '{}'", link.name),
                message: "a wheel needs an <inertial> (its spin inertia about the axle)".into(),
            });
        };
        let [ixx, ixy, ixz, iyy, iyz, izz] = inr.inertia;
        let li = DMat3::from_cols(
            DVec3::new(ixx, ixy, ixz),
            DVec3::new(ixy, iyy, iyz),
            DVec3::new(ixz, iyz, izz),
        );
        let a_local = Frame::from_origin(&inr.origin).rot.inverse() * DVec3::from_array(j.axis);
        let spin_inertia = a_local.dot(li * a_local);
        Ok(WheelDesc {
            joint: j.name.clone(),
            link: link.name.clone(),
            body: tree.body_of(l),
            centre: f.pos,
            axis,
            radius,
            width,
            spin_inertia,
            driven,
        })
    }

    /// The caster of extension element `e`: its link's sphere, in its body.
    fn caster(&self, tree: &Tree, e: &ExtElement) -> Result<CasterDesc, UrdfError> {
        let u = self.u;
        let ln = e.attrs.get("link").ok_or_else(|| {
            self.ext
                .err(e.line, "terrasim > caster", "missing attribute `link`")
        })?;
        let &l = self.link_idx.get(ln.as_str()).ok_or_else(|| {
            self.ext.err(
                e.line,
                "terrasim > caster",
                format!("names link '{ln}', which does not exist"),
            )
        })?;
        let link = &u.links[l];
        let sphere = link.collisions.iter().find_map(|s| match s.geometry {
            Geometry::Sphere(r) => Some((s, r)),
            _ => None,
        });
        let Some((s, radius)) = sphere else {
            return Err(UrdfError {
                file: u.file.clone(),
                line: link.line,
                element: format!("link '{}'", link.name),
                message: "a caster needs a <sphere> collision".into(),
            });
        };
        let f = tree.frame_in_body(l).mul(&Frame::from_origin(&s.origin));
        Ok(CasterDesc {
            link: link.name.clone(),
            body: tree.body_of(l),
            centre: f.pos,
            radius,
            rolling_resistance: self.ext.num(
                e,
                "rolling_resistance",
                non_negative,
                "a coefficient >= 0",
            )?,
        })
    }

    /// The tyre data of the extension's `<tyre>` element.
    fn tyre(&self) -> Result<TyreData, UrdfError> {
        let t = self.ext.one("tyre")?;
        let slices = self.ext.num(
            t,
            "slices",
            |v| (1.0..=9.0).contains(&v) && v.fract() == 0.0,
            "an integer 1..=9",
        )? as usize;
        Ok(TyreData {
            radial_stiffness: self.ext.num(
                t,
                "radial_stiffness",
                positive,
                "a stiffness > 0 in N/m",
            )?,
            radial_damping: self.ext.num(
                t,
                "radial_damping",
                non_negative,
                "a damping >= 0 in N s/m",
            )?,
            relaxation_length: self.ext.num(
                t,
                "relaxation_length",
                positive,
                "a length > 0 in m",
            )?,
            lateral_relaxation_length: self.ext.num(
                t,
                "lateral_relaxation_length",
                positive,
                "a length > 0 in m",
            )?,
            rolling_resistance: self.ext.num(
                t,
                "rolling_resistance",
                non_negative,
                "a coefficient >= 0",
            )?,
            low_speed_damping: self.ext.num(
                t,
                "low_speed_damping",
                non_negative,
                "a damping >= 0 in N s/m",
            )?,
            low_speed: self
                .ext
                .num(t, "low_speed", positive, "a speed > 0 in m/s")?,
            slip_speed_floor: self.ext.num(
                t,
                "slip_speed_floor",
                positive,
                "a speed > 0 in m/s",
            )?,
            rolling_speed: self
                .ext
                .num(t, "rolling_speed", positive, "a speed > 0 in m/s")?,
            slices,
        })
    }

    /// The drivetrain data of the extension's `<motor>` and `<drive>` elements.
    fn drive(&self) -> Result<DriveData, UrdfError> {
        let m = self.ext.one("motor")?;
        let d = self.ext.one("drive")?;
        Ok(DriveData {
            stall_torque: self
                .ext
                .num(m, "stall_torque", positive, "a torque > 0 in N m")?,
            no_load_speed: self
                .ext
                .num(m, "no_load_speed", positive, "a speed > 0 in rad/s")?,
            torque_limit: self
                .ext
                .num(m, "torque_limit", positive, "a torque > 0 in N m")?,
            viscous_damping: self.ext.num(
                d,
                "viscous_damping",
                non_negative,
                "a damping >= 0 in N m s/rad",
            )?,
            yaw_damping: self.ext.num(
                d,
                "yaw_damping",
                non_negative,
                "a damping >= 0 in N m s/rad",
            )?,
            speed_loop: match self.ext.all("speed_loop").as_slice() {
                [] => None,
                [e] => Some(SpeedLoop {
                    kp: self.ext.num(e, "kp", positive, "a gain > 0 in N m s/rad")?,
                    ki: self
                        .ext
                        .num(e, "ki", non_negative, "a gain >= 0 in N m/rad")?,
                }),
                [_, second, ..] => {
                    return Err(self.ext.err(
                        second.line,
                        "terrasim > speed_loop",
                        "appears twice",
                    ));
                }
            },
        })
    }
}

/// The robot's rigid bodies over its link tree: a body is the root link or
/// a pivot's child with every link fixed to it below.
struct Tree {
    /// The root link of each body: the tree's root, then each pivot's child.
    body_links: Vec<usize>,
    /// Per link: its body's index.
    body: Vec<usize>,
    /// Per link: its pose in its body's frame.
    frame: Vec<Frame>,
}

impl Tree {
    /// The bodies over the link tree, each link's body and pose computed
    /// once, parents before children (linear in the links).
    fn new(b: &Builder, pivot_joints: &[&super::urdf::Joint]) -> Self {
        let u = b.u;
        let n = u.links.len();
        let root = (0..n)
            .find(|&k| b.parent_joint[k].is_none())
            .expect("one root");
        let mut body_links = vec![root];
        for p in pivot_joints {
            body_links.push(b.link_idx[p.child.as_str()]);
        }
        let mut body = vec![usize::MAX; n];
        let mut frame = vec![Frame::IDENTITY; n];
        for (i, &l) in body_links.iter().enumerate() {
            body[l] = i;
        }
        for k in 0..n {
            // Walk up to a link already placed, then place the path down.
            let mut path = Vec::new();
            let mut l = k;
            while body[l] == usize::MAX {
                path.push(l);
                let j = &u.joints[b.parent_joint[l].expect("a body root above")];
                l = b.link_idx[j.parent.as_str()];
            }
            for &c in path.iter().rev() {
                let j = &u.joints[b.parent_joint[c].expect("non-root")];
                let p = b.link_idx[j.parent.as_str()];
                body[c] = body[p];
                frame[c] = frame[p].mul(&Frame::from_origin(&j.origin));
            }
        }
        Self {
            body_links,
            body,
            frame,
        }
    }

    /// Pose of link `l` in its body's frame.
    fn frame_in_body(&self, l: usize) -> Frame {
        self.frame[l]
    }

    /// Index of link `l`'s body.
    fn body_of(&self, l: usize) -> usize {
        self.body[l]
    }
}

fn placed(link: &str, f: &Frame, s: &Shape) -> BodyShape {
    BodyShape {
        link: link.to_string(),
        frame: f.mul(&Frame::from_origin(&s.origin)),
        geometry: s.geometry.clone(),
    }
}
