//! A strict URDF reader (roxmltree): links, joints, inertials, collision
//! geometry and the `<terrasim>` extension element, with every error naming
//! the file, the line and the element.
//!
//! urdf-rs was tried first: it fills in defaults for a missing `<limit>`,
//! `<inertial>` or `<axis>`, so "pivot without limits" or "link without mass"
//! cannot be told from a zero, and its errors carry no line numbers.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

/// A URDF that cannot be used, with where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfError {
    /// The URDF file.
    pub file: PathBuf,
    /// 1-based line of the offending element (0 if the file as a whole).
    pub line: u32,
    /// The element, e.g. `joint 'rear_pivot'` or `link 'chassis' > inertial > mass`.
    pub element: String,
    /// What is wrong and what was expected.
    pub message: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(
                f,
                "{}:{}: <{}>: {}",
                self.file.display(),
                self.line,
                self.element,
                self.message
            )
        } else {
            write!(
                f,
                "{}: <{}>: {}",
                self.file.display(),
                self.element,
                self.message
            )
        }
    }
}

impl std::error::Error for UrdfError {}

/// Rigid transform from URDF `<origin xyz rpy>`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Origin {
    /// Translation, m.
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (fixed axes x, y, z), rad.
    pub rpy: [f64; 3],
}

/// Collision or visual geometry.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Box with full side lengths, m.
    Box([f64; 3]),
    /// Cylinder along its local z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
    },
    /// Sphere radius, m.
    Sphere(f64),
    /// Mesh file.
    Mesh {
        /// Resolved path.
        path: PathBuf,
        /// Scale per axis (-).
        scale: [f64; 3],
    },
}

/// A shape placed in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// Placement in the link frame.
    pub origin: Origin,
    /// The geometry.
    pub geometry: Geometry,
}

/// Mass properties of a link.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// Frame of the centre of mass and inertia axes in the link frame.
    pub origin: Origin,
    /// Mass, kg.
    pub mass: f64,
    /// Inertia about the CoM in the inertial frame [ixx, ixy, ixz, iyy, iyz, izz], kg m^2.
    pub inertia: [f64; 6],
}

/// One `<link>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Name.
    pub name: String,
    /// Line in the file.
    pub line: u32,
    /// Mass properties (None for a massless frame link).
    pub inertial: Option<Inertial>,
    /// Collision shapes.
    pub collisions: Vec<Shape>,
    /// Visual shapes.
    pub visuals: Vec<Shape>,
}

/// URDF joint types terrasim knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rigid.
    Fixed,
    /// Rotation about the axis, unlimited.
    Continuous,
    /// Rotation about the axis within limits.
    Revolute,
    /// Translation along the axis.
    Prismatic,
    /// Free 6-DOF.
    Floating,
    /// Planar.
    Planar,
}

/// One `<joint>`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name.
    pub name: String,
    /// Line in the file.
    pub line: u32,
    /// Type.
    pub kind: JointKind,
    /// Parent link name.
    pub parent: String,
    /// Child link name.
    pub child: String,
    /// Child frame in the parent frame.
    pub origin: Origin,
    /// Unit axis in the joint frame.
    pub axis: [f64; 3],
    /// Position limits [lower, upper] (rad or m), if a `<limit>` with both is present.
    pub limits: Option<[f64; 2]>,
    /// Viscous damping from `<dynamics damping>`, N m s/rad (0 if absent).
    pub damping: f64,
}

/// The parsed URDF: links, joints and the raw `<terrasim>` attributes.
#[derive(Clone, Debug, PartialEq)]
pub struct Urdf {
    /// File it came from.
    pub file: PathBuf,
    /// Robot name.
    pub name: String,
    /// Links in file order.
    pub links: Vec<Link>,
    /// Joints in file order.
    pub joints: Vec<Joint>,
    /// Children of `<terrasim>`: (tag, line, attributes).
    pub extension: Option<Vec<ExtElement>>,
}

/// One child element of `<terrasim>`.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtElement {
    /// Tag name.
    pub tag: String,
    /// Line in the file.
    pub line: u32,
    /// Attributes.
    pub attrs: HashMap<String, String>,
}

struct Ctx<'a> {
    file: &'a Path,
    doc: &'a Document<'a>,
}

impl Ctx<'_> {
    fn err(&self, node: Node, element: impl Into<String>, message: impl Into<String>) -> UrdfError {
        UrdfError {
            file: self.file.to_path_buf(),
            line: self.doc.text_pos_at(node.range().start).row,
            element: element.into(),
            message: message.into(),
        }
    }

    fn attr<'n>(&self, node: Node<'n, 'n>, what: &str, name: &str) -> Result<&'n str, UrdfError> {
        node.attribute(name)
            .ok_or_else(|| self.err(node, what, format!("missing attribute `{name}`")))
    }

    fn num(&self, node: Node, what: &str, name: &str) -> Result<f64, UrdfError> {
        let s = self.attr(node, what, name)?;
        parse_num(s).ok_or_else(|| {
            self.err(
                node,
                what,
                format!("attribute `{name}`: expected a finite number, got `{s}`"),
            )
        })
    }

    fn vec3(
        &self,
        node: Node,
        what: &str,
        name: &str,
        default: [f64; 3],
    ) -> Result<[f64; 3], UrdfError> {
        let Some(s) = node.attribute(name) else {
            return Ok(default);
        };
        let v: Vec<Option<f64>> = s.split_whitespace().map(parse_num).collect();
        match v.as_slice() {
            [Some(a), Some(b), Some(c)] => Ok([*a, *b, *c]),
            _ => Err(self.err(
                node,
                what,
                format!("attribute `{name}`: expected three finite numbers, got `{s}`"),
            )),
        }
    }

    fn origin(&self, parent: Node, what: &str) -> Result<Origin, UrdfError> {
        match child(parent, "origin") {
            None => Ok(Origin::default()),
            Some(o) => {
                let w = format!("{what} > origin");
                Ok(Origin {
                    xyz: self.vec3(o, &w, "xyz", [0.0; 3])?,
                    rpy: self.vec3(o, &w, "rpy", [0.0; 3])?,
                })
            }
        }
    }
}

fn parse_num(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

fn child<'a>(node: Node<'a, 'a>, tag: &str) -> Option<Node<'a, 'a>> {
    node.children().find(|c| c.has_tag_name(tag))
}

fn children<'a>(node: Node<'a, 'a>, tag: &'a str) -> impl Iterator<Item = Node<'a, 'a>> {
    node.children().filter(move |c| c.has_tag_name(tag))
}

/// Read and parse a URDF file.
pub fn read(path: &Path) -> Result<Urdf, UrdfError> {
    let file_err = |message: String| UrdfError {
        file: path.to_path_buf(),
        line: 0,
        element: "robot".into(),
        message,
    };
    let text = crate::input::read_text(path, "URDF")
        .map_err(|e| file_err(format!("cannot read file: {}", e.reason())))?;
    parse(&text, path)
}

/// Parse URDF text; `path` names the file in errors and anchors relative mesh paths.
pub fn parse(text: &str, path: &Path) -> Result<Urdf, UrdfError> {
    let file_err = |line: u32, message: String| UrdfError {
        file: path.to_path_buf(),
        line,
        element: "robot".into(),
        message,
    };
    precheck(text, &file_err)?;
    let doc = Document::parse(text).map_err(|e| {
        let p = e.pos();
        file_err(p.row, format!("malformed XML: {e}"))
    })?;
    let cx = Ctx {
        file: path,
        doc: &doc,
    };
    let root = doc.root_element();
    if !root.has_tag_name("robot") {
        return Err(cx.err(
            root,
            root.tag_name().name(),
            "the root element must be <robot>",
        ));
    }
    if let Some(x) = root.descendants().find(|n| {
        n.is_element() && n.tag_name().name().starts_with("xacro")
            || n.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains("xacro"))
    }) {
        return Err(cx.err(
            x,
            x.tag_name().name(),
            "leftover xacro element: run xacro on the file first",
        ));
    }
    let name = root.attribute("name").unwrap_or("robot").to_string();
    // Line numbers by binary search over the line starts: roxmltree's
    // text_pos_at scans from the start of the text, quadratic over a file.
    let lines = Lines::new(text);

    let (links, seen) = read_links(&cx, root, &lines, path)?;
    let mut joints = Vec::new();
    let mut seen_joints: HashMap<String, u32> = HashMap::new();
    for j in children(root, "joint") {
        joints.push(read_joint(&cx, j, &lines, &seen, &mut seen_joints)?);
    }

    let extension = child(root, "terrasim").map(|t| extension_elements(&lines, t));

    Ok(Urdf {
        file: path.to_path_buf(),
        name,
        links,
        joints,
        extension,
    })
}

/// What makes a text no URDF before any XML is read: nothing in it, or a
/// xacro substitution left in it.
fn precheck(text: &str, file_err: &dyn Fn(u32, String) -> UrdfError) -> Result<(), UrdfError> {
    if text.trim().is_empty() {
        return Err(file_err(
            0,
            "the file is empty; expected a <robot> document".into(),
        ));
    }
    if let Some(k) = text.find("$(") {
        let line = text[..k].matches('\n').count() as u32 + 1;
        let end = text[k..].find(')').map_or(text.len(), |e| k + e + 1);
        return Err(file_err(
            line,
            format!(
                "leftover xacro substitution `{}`: run xacro on the file first",
                &text[k..end.min(k + 60)]
            ),
        ));
    }
    Ok(())
}

/// Every `<link>`: its inertial, collisions and visuals; names unique.
/// Returns them with the line each name was first seen on.
fn read_links(
    cx: &Ctx,
    root: roxmltree::Node,
    lines: &Lines,
    path: &Path,
) -> Result<(Vec<Link>, HashMap<String, u32>), UrdfError> {
    let mut links = Vec::new();
    let mut seen: HashMap<String, u32> = HashMap::new();
    for l in children(root, "link") {
        let lname = cx.attr(l, "link", "name")?.to_string();
        let what = format!("link '{lname}'");
        let line = lines.line(l.range().start);
        if let Some(first) = seen.insert(lname.clone(), line) {
            return Err(cx.err(
                l,
                &what,
                format!("duplicate link name (first defined on line {first})"),
            ));
        }
        let inertial = match child(l, "inertial") {
            None => None,
            Some(i) => Some(read_inertial(cx, i, &what)?),
        };
        let mut collisions = Vec::new();
        for c in children(l, "collision") {
            collisions.push(read_shape(cx, c, &format!("{what} > collision"), path)?);
        }
        let mut visuals = Vec::new();
        for v in children(l, "visual") {
            visuals.push(read_shape(cx, v, &format!("{what} > visual"), path)?);
        }
        links.push(Link {
            name: lname,
            line,
            inertial,
            collisions,
            visuals,
        });
    }
    if links.is_empty() {
        return Err(cx.err(root, "robot", "no <link> elements"));
    }
    Ok((links, seen))
}

/// One `<joint>`: its kind, links (which must exist in `links`), origin,
/// axis, limits and damping; its name unique among `seen_joints`.
fn read_joint(
    cx: &Ctx,
    j: roxmltree::Node,
    lines: &Lines,
    seen: &HashMap<String, u32>,
    seen_joints: &mut HashMap<String, u32>,
) -> Result<Joint, UrdfError> {
    let jname = cx.attr(j, "joint", "name")?.to_string();
    let what = format!("joint '{jname}'");
    let line = lines.line(j.range().start);
    if let Some(first) = seen_joints.insert(jname.clone(), line) {
        return Err(cx.err(
            j,
            &what,
            format!("duplicate joint name (first defined on line {first})"),
        ));
    }
    let ty = cx.attr(j, &what, "type")?;
    let kind = match ty {
        "fixed" => JointKind::Fixed,
        "continuous" => JointKind::Continuous,
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        "floating" => JointKind::Floating,
        "planar" => JointKind::Planar,
        other => {
            return Err(cx.err(
                j,
                &what,
                format!("unknown joint type `{other}`; expected fixed, continuous, revolute, prismatic, floating or planar"),
            ));
        }
    };
    let link_of = |tag: &str| -> Result<String, UrdfError> {
        let n =
            child(j, tag).ok_or_else(|| cx.err(j, &what, format!("missing <{tag} link=...>")))?;
        let l = cx.attr(n, &format!("{what} > {tag}"), "link")?;
        if !seen.contains_key(l) {
            return Err(cx.err(
                n,
                format!("{what} > {tag}"),
                format!("names link '{l}', which does not exist"),
            ));
        }
        Ok(l.to_string())
    };
    let parent = link_of("parent")?;
    let child_link = link_of("child")?;
    let origin = cx.origin(j, &what)?;
    let axis = match child(j, "axis") {
        None => [1.0, 0.0, 0.0],
        Some(a) => {
            let v = cx.vec3(a, &format!("{what} > axis"), "xyz", [1.0, 0.0, 0.0])?;
            unit_axis(v, kind).map_err(|m| cx.err(a, format!("{what} > axis"), m))?
        }
    };
    let limits = match child(j, "limit") {
        Some(l) if l.has_attribute("lower") && l.has_attribute("upper") => {
            let w = format!("{what} > limit");
            Some([cx.num(l, &w, "lower")?, cx.num(l, &w, "upper")?])
        }
        _ => None,
    };
    let damping = match child(j, "dynamics") {
        Some(d) if d.has_attribute("damping") => {
            let v = cx.num(d, &format!("{what} > dynamics"), "damping")?;
            if v < 0.0 {
                return Err(cx.err(
                    d,
                    format!("{what} > dynamics"),
                    format!("damping must be >= 0, got {v}"),
                ));
            }
            v
        }
        _ => 0.0,
    };
    Ok(Joint {
        name: jname,
        line,
        kind,
        parent,
        child: child_link,
        origin,
        axis,
        limits,
        damping,
    })
}

/// 1-based line of a byte offset, by binary search over the line starts.
struct Lines(Vec<usize>);

impl Lines {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Self(starts)
    }

    fn line(&self, offset: usize) -> u32 {
        self.0.partition_point(|&s| s <= offset) as u32
    }
}

/// The child elements of a `<terrasim>` element.
fn extension_elements(lines: &Lines, t: Node) -> Vec<ExtElement> {
    t.children()
        .filter(|c| c.is_element())
        .map(|c| ExtElement {
            tag: c.tag_name().name().to_string(),
            line: lines.line(c.range().start),
            attrs: c
                .attributes()
                .map(|a| (a.name().to_string(), a.value().to_string()))
                .collect(),
        })
        .collect()
}

/// Parse a `<terrasim>...</terrasim>` element on its own (the extension of
/// a robot given in code); `path` names it in errors, lines count in `text`.
pub fn parse_extension(text: &str, path: &Path) -> Result<Vec<ExtElement>, UrdfError> {
    let err = |line: u32, message: String| UrdfError {
        file: path.to_path_buf(),
        line,
        element: "terrasim".into(),
        message,
    };
    let doc = Document::parse(text).map_err(|e| err(e.pos().row, format!("malformed XML: {e}")))?;
    let root = doc.root_element();
    if !root.has_tag_name("terrasim") {
        return Err(err(
            doc.text_pos_at(root.range().start).row,
            format!(
                "expected a <terrasim> element, got <{}>",
                root.tag_name().name()
            ),
        ));
    }
    Ok(extension_elements(&Lines::new(text), root))
}

fn read_inertial(cx: &Ctx, i: Node, what: &str) -> Result<Inertial, UrdfError> {
    let w = format!("{what} > inertial");
    let origin = cx.origin(i, &w)?;
    let m = child(i, "mass").ok_or_else(|| cx.err(i, &w, "missing <mass value=...>"))?;
    let mass = cx.num(m, &format!("{w} > mass"), "value")?;
    if let Some(message) = mass_problem(mass) {
        return Err(cx.err(m, format!("{w} > mass"), message));
    }
    let n = child(i, "inertia").ok_or_else(|| cx.err(i, &w, "missing <inertia ixx=... />"))?;
    let wi = format!("{w} > inertia");
    let mut v = [0.0; 6];
    for (k, name) in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]
        .iter()
        .enumerate()
    {
        v[k] = cx.num(n, &wi, name)?;
    }
    if let Some(message) = inertia_problem(&v) {
        return Err(cx.err(n, &wi, message));
    }
    Ok(Inertial {
        origin,
        mass,
        inertia: v,
    })
}

/// A joint axis made unit length; a zero axis is an error unless the joint
/// is fixed (where it is never used).
pub(super) fn unit_axis(v: [f64; 3], kind: JointKind) -> Result<[f64; 3], &'static str> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n < 1e-9 && kind != JointKind::Fixed {
        return Err("zero axis; expected a non-zero direction");
    }
    Ok(if n < 1e-9 {
        v
    } else {
        [v[0] / n, v[1] / n, v[2] / n]
    })
}

/// What is wrong with a link's mass, if anything.
pub(super) fn mass_problem(mass: f64) -> Option<String> {
    (mass <= 0.0 || !mass.is_finite())
        .then(|| format!("mass must be positive and finite, got {mass}"))
}

/// What is wrong with an inertia [ixx, ixy, ixz, iyy, iyz, izz], if anything:
/// positive principal moments that satisfy the triangle inequality.
pub(super) fn inertia_problem(v: &[f64; 6]) -> Option<String> {
    let (ixx, iyy, izz) = (v[0], v[3], v[5]);
    if ixx <= 0.0 || iyy <= 0.0 || izz <= 0.0 {
        return Some(format!(
            "principal moments must be positive, got ixx={ixx} iyy={iyy} izz={izz}"
        ));
    }
    if ixx + iyy < izz * (1.0 - 1e-6)
        || iyy + izz < ixx * (1.0 - 1e-6)
        || ixx + izz < iyy * (1.0 - 1e-6)
    {
        return Some(format!(
            "moments violate the triangle inequality: ixx={ixx} iyy={iyy} izz={izz}"
        ));
    }
    None
}

fn read_shape(cx: &Ctx, s: Node, what: &str, file: &Path) -> Result<Shape, UrdfError> {
    let origin = cx.origin(s, what)?;
    let g = child(s, "geometry").ok_or_else(|| cx.err(s, what, "missing <geometry>"))?;
    let gw = format!("{what} > geometry");
    let e = g.children().find(|c| c.is_element()).ok_or_else(|| {
        cx.err(
            g,
            &gw,
            "empty <geometry>; expected box, cylinder, sphere or mesh",
        )
    })?;
    let pos = |v: f64, name: &str, node: Node| -> Result<f64, UrdfError> {
        if v > 0.0 {
            Ok(v)
        } else {
            Err(cx.err(
                node,
                format!("{gw} > {}", node.tag_name().name()),
                format!("{name} must be positive, got {v}"),
            ))
        }
    };
    let geometry = match e.tag_name().name() {
        "box" => {
            let sz = cx.vec3(e, &format!("{gw} > box"), "size", [f64::NAN; 3])?;
            if sz[0].is_nan() {
                return Err(cx.err(e, format!("{gw} > box"), "missing attribute `size`"));
            }
            for v in sz {
                pos(v, "size", e)?;
            }
            Geometry::Box(sz)
        }
        "cylinder" => {
            let w = format!("{gw} > cylinder");
            Geometry::Cylinder {
                radius: pos(cx.num(e, &w, "radius")?, "radius", e)?,
                length: pos(cx.num(e, &w, "length")?, "length", e)?,
            }
        }
        "sphere" => Geometry::Sphere(pos(
            cx.num(e, &format!("{gw} > sphere"), "radius")?,
            "radius",
            e,
        )?),
        "mesh" => {
            let w = format!("{gw} > mesh");
            let f = cx.attr(e, &w, "filename")?;
            let path = resolve_mesh(f, file).map_err(|m| cx.err(e, &w, m))?;
            let scale = cx.vec3(e, &w, "scale", [1.0; 3])?;
            Geometry::Mesh { path, scale }
        }
        other => {
            return Err(cx.err(
                e,
                &gw,
                format!("unknown geometry <{other}>; expected box, cylinder, sphere or mesh"),
            ));
        }
    };
    Ok(Shape { origin, geometry })
}

/// Resolve a mesh filename: relative to the URDF, `file://`, or
/// `package://NAME/...` searched in ROS_PACKAGE_PATH and next to the URDF.
pub(super) fn resolve_mesh(name: &str, urdf: &Path) -> Result<PathBuf, String> {
    let dir = urdf.parent().unwrap_or(Path::new("."));
    if let Some(rest) = name.strip_prefix("package://") {
        let (pkg, sub) = rest.split_once('/').unwrap_or((rest, ""));
        let mut roots: Vec<PathBuf> = std::env::var("ROS_PACKAGE_PATH")
            .map(|p| p.split(':').map(PathBuf::from).collect())
            .unwrap_or_default();
        roots.push(dir.to_path_buf());
        if let Some(up) = dir.parent() {
            roots.push(up.to_path_buf());
        }
        for r in &roots {
            let cand = r.join(pkg).join(sub);
            if cand.exists() {
                return Ok(cand);
            }
            if r.file_name().is_some_and(|n| n == pkg) && r.join(sub).exists() {
                return Ok(r.join(sub));
            }
        }
        return Err(format!(
            "unresolvable `{name}`: package '{pkg}' not found in ROS_PACKAGE_PATH or beside the URDF"
        ));
    }
    let p = name.strip_prefix("file://").unwrap_or(name);
    let p = if Path::new(p).is_absolute() {
        PathBuf::from(p)
    } else {
        dir.join(p)
    };
    Ok(p)
}
