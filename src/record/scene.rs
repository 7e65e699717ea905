//! The static scene of a run (`/scene`, `foxglove.SceneUpdate`): the
//! terrain mesh coloured by surface, the obstacles, every robot's visual
//! shapes (URDF meshes embedded) and the formation's leaders with their
//! paths and rest rings, each in its own frame of the `/tf` tree.

use std::path::Path;

use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, LinePrimitive, ModelPrimitive, Point3, Pose,
    Quaternion, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, TriangleListPrimitive,
    Vector3, line_primitive,
};
use rapier3d::glamx::{DQuat, DVec3};

use crate::robot::Frame;
use crate::robot::urdf::Geometry;
use crate::scenario::ObstacleSpec;
use crate::sim::World;

/// The scene's topic.
pub(super) const TOPIC: &str = "/scene";

/// Surface colours (RGB, 0..1) by surface index, cycled: grey, blue,
/// brown, sand, green, white. The terrain figure uses them too.
pub(crate) const SURFACE_PALETTE: [[f64; 3]; 6] = [
    [0.55, 0.55, 0.55],
    [0.35, 0.45, 0.75],
    [0.55, 0.40, 0.25],
    [0.85, 0.75, 0.45],
    [0.40, 0.60, 0.35],
    [0.90, 0.90, 0.95],
];

pub(super) fn v3(v: DVec3) -> Vector3 {
    Vector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(super) fn quat(q: DQuat) -> Quaternion {
    Quaternion {
        x: q.x,
        y: q.y,
        z: q.z,
        w: q.w,
    }
}

pub(super) fn pose(f: &Frame) -> Pose {
    Pose {
        position: Some(v3(f.pos)),
        orientation: Some(quat(f.rot)),
    }
}

pub(super) fn stamp(ns: u64) -> Timestamp {
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

pub(super) fn colour(r: f64, g: f64, b: f64) -> Color {
    Color { r, g, b, a: 1.0 }
}

fn primitive(e: &mut SceneEntity, f: &Frame, g: &Geometry, c: Color) {
    match g {
        Geometry::Box(s) => e.cubes.push(CubePrimitive {
            pose: Some(pose(f)),
            size: Some(Vector3 {
                x: s[0],
                y: s[1],
                z: s[2],
            }),
            color: Some(c),
        }),
        Geometry::Cylinder { radius, length } => e.cylinders.push(CylinderPrimitive {
            pose: Some(pose(f)),
            size: Some(Vector3 {
                x: 2.0 * radius,
                y: 2.0 * radius,
                z: *length,
            }),
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Some(c),
        }),
        Geometry::Sphere(r) => e.spheres.push(SpherePrimitive {
            pose: Some(pose(f)),
            size: Some(Vector3 {
                x: 2.0 * r,
                y: 2.0 * r,
                z: 2.0 * r,
            }),
            color: Some(c),
        }),
        Geometry::Mesh { path, scale } => e.models.push(model(f, path, *scale, c)),
    }
}

/// Mesh files up to this size are embedded in the scene; a larger one is
/// referenced by its `file://` URL (which Foxglove's desktop app opens).
pub(super) const MESH_EMBED_BYTES: u64 = 8 << 20;

/// A URDF mesh as a model: the file's bytes with its media type, or its
/// URL when too large, unreadable or of a type Foxglove cannot embed.
fn model(f: &Frame, path: &Path, scale: [f64; 3], c: Color) -> ModelPrimitive {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let media_type = match ext.as_str() {
        "stl" => "model/stl",
        "dae" => "model/vnd.collada+xml",
        "glb" => "model/gltf-binary",
        "gltf" => "model/gltf+json",
        "obj" => "model/obj",
        _ => "",
    };
    let data = (!media_type.is_empty())
        .then(|| crate::input::read_bytes(path, "mesh", MESH_EMBED_BYTES).ok())
        .flatten();
    let url = if data.is_some() {
        String::new()
    } else {
        let abs = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
        format!("file://{}", abs.display())
    };
    ModelPrimitive {
        pose: Some(pose(f)),
        scale: Some(Vector3 {
            x: scale[0],
            y: scale[1],
            z: scale[2],
        }),
        color: Some(c),
        override_color: false,
        url,
        media_type: if data.is_some() {
            media_type.into()
        } else {
            String::new()
        },
        data: data.unwrap_or_default().into(),
    }
}

/// The frame of leader `k` in `/tf`.
pub(super) fn leader_frame(k: usize) -> String {
    format!("formation/leader{k}")
}

/// Obstacles, in the world frame where the physics places them.
fn obstacles(w: &World) -> Vec<SceneEntity> {
    let c = colour(0.45, 0.35, 0.3);
    w.model
        .obstacles
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let (centre, yaw) = o.placement(|x, y| w.model.terrain.grid.height(x, y));
            let f = Frame {
                pos: DVec3::from_array(centre),
                rot: DQuat::from_rotation_z(yaw),
            };
            let g = match o {
                ObstacleSpec::Box { size, .. } => Geometry::Box(*size),
                ObstacleSpec::Cylinder { radius, height, .. } => Geometry::Cylinder {
                    radius: *radius,
                    length: *height,
                },
            };
            let mut e = SceneEntity {
                frame_id: "world".into(),
                id: format!("obstacle{k}"),
                frame_locked: true,
                ..Default::default()
            };
            primitive(&mut e, &f, &g, c);
            e
        })
        .collect()
}

/// A line on the ground through `xy` points, lifted `lift` m above it.
fn ground_line(w: &World, xy: &[[f64; 2]], lift: f64, closed: bool, c: Color) -> LinePrimitive {
    let kind = if closed {
        line_primitive::Type::LineLoop
    } else {
        line_primitive::Type::LineStrip
    };
    LinePrimitive {
        r#type: kind as i32,
        pose: Some(pose(&Frame::IDENTITY)),
        thickness: 2.0,
        scale_invariant: true,
        points: xy
            .iter()
            .map(|p| Point3 {
                x: p[0],
                y: p[1],
                z: w.model.terrain.grid.height(p[0], p[1]) + lift,
            })
            .collect(),
        color: Some(c),
        ..Default::default()
    }
}

/// Each leader: a marker in its own frame (moved through `/tf`) and, in the
/// world frame, its path and the ring at the leader well's rest distance
/// h0 around the path's last vertex (where the team settles); each team
/// robot's pair-well ring.
fn leaders(w: &World) -> Vec<SceneEntity> {
    let Some(f) = &w.model.formation else {
        return Vec::new();
    };
    let red = colour(0.85, 0.15, 0.15);
    let mut out = Vec::new();
    for (k, l) in f.leader.iter().enumerate() {
        let mut marker = SceneEntity {
            frame_id: leader_frame(k),
            id: leader_frame(k),
            frame_locked: true,
            ..Default::default()
        };
        let up = Frame {
            pos: DVec3::new(0.0, 0.0, 0.25),
            rot: DQuat::IDENTITY,
        };
        primitive(&mut marker, &up, &Geometry::Sphere(0.25), red);
        out.push(marker);
        let end = *l.path.last().expect("a leader has a position");
        let h0 = f.leader_well.rest;
        let ring: Vec<[f64; 2]> = (0..96)
            .map(|j| {
                let a = std::f64::consts::TAU * j as f64 / 96.0;
                [end[0] + h0 * a.cos(), end[1] + h0 * a.sin()]
            })
            .collect();
        let mut lines = vec![ground_line(w, &ring, 0.05, true, colour(0.9, 0.6, 0.2))];
        if l.path.len() > 1 {
            lines.push(ground_line(w, &l.path, 0.05, false, red));
        }
        out.push(SceneEntity {
            frame_id: "world".into(),
            id: format!("{}/path", leader_frame(k)),
            frame_locked: true,
            lines,
            ..Default::default()
        });
    }
    // Each robot of the team (those the formation stack drives) carries
    // the inter-robot well's rest ring, radius d0 / 2 in its root frame:
    // two neighbours at the rest distance have touching rings, as in
    // formation.png.
    let r0 = 0.5 * f.pair_well.rest;
    let ring: Vec<Point3> = (0..=64)
        .map(|j| {
            let a = std::f64::consts::TAU * j as f64 / 64.0;
            Point3 {
                x: r0 * a.cos(),
                y: r0 * a.sin(),
                z: 0.0,
            }
        })
        .collect();
    for (r, _) in w
        .model
        .robots
        .iter()
        .zip(&w.state.robots)
        .filter(|(_, s)| s.drive.trace().is_some())
    {
        let root = format!("{}/{}", r.name, r.desc.bodies[0].name);
        out.push(SceneEntity {
            id: format!("{}/pair_well", r.name),
            frame_id: root,
            frame_locked: true,
            lines: vec![LinePrimitive {
                r#type: line_primitive::Type::LineStrip as i32,
                pose: Some(pose(&Frame::IDENTITY)),
                thickness: 2.0,
                scale_invariant: true,
                points: ring.clone(),
                color: Some(colour(0.2, 0.5, 0.9)),
                ..Default::default()
            }],
            ..Default::default()
        });
    }
    out
}

/// The static scene: terrain mesh (coloured by surface), obstacles, every
/// robot's shapes and the formation's leaders.
pub(super) fn scene_update(w: &World) -> SceneUpdate {
    let mut entities = Vec::new();
    let g = &w.model.terrain.grid;
    let palette = SURFACE_PALETTE.map(|[r, g, b]| colour(r, g, b));
    let several = w.model.terrain.surfaces.names.len() > 1;
    let (xs, ys) = (
        mesh_axis(g.x0, g.dx, g.cols, several),
        mesh_axis(g.y0, g.dy, g.rows, several),
    );
    let mut points = Vec::with_capacity(xs.len() * ys.len());
    let mut colors = Vec::new();
    for &y in &ys {
        for &x in &xs {
            points.push(Point3 {
                x,
                y,
                z: g.height(x, y),
            });
            if several {
                colors.push(
                    palette[w.model.terrain.surfaces.surface_at(x, y) as usize % palette.len()],
                );
            }
        }
    }
    let (rows, cols) = (ys, xs);
    let nc = cols.len() as u32;
    let mut indices = Vec::new();
    for i in 0..rows.len() as u32 - 1 {
        for j in 0..nc - 1 {
            let a = i * nc + j;
            indices.extend_from_slice(&[a, a + 1, a + nc, a + 1, a + nc + 1, a + nc]);
        }
    }
    entities.push(SceneEntity {
        frame_id: "world".into(),
        id: "terrain".into(),
        frame_locked: true,
        triangles: vec![TriangleListPrimitive {
            pose: Some(pose(&Frame::IDENTITY)),
            points,
            color: (!several).then_some(palette[0]),
            colors,
            indices,
        }],
        ..Default::default()
    });
    for r in &w.model.robots {
        for b in &r.desc.bodies {
            let mut e = SceneEntity {
                frame_id: format!("{}/{}", r.name, b.name),
                id: format!("{}/{}", r.name, b.name),
                frame_locked: true,
                ..Default::default()
            };
            let wheel_links: Vec<&str> = r.desc.wheels.iter().map(|x| x.link.as_str()).collect();
            for s in b
                .visuals
                .iter()
                .filter(|s| !wheel_links.contains(&s.link.as_str()))
            {
                primitive(&mut e, &s.frame, &s.geometry, colour(0.85, 0.45, 0.1));
            }
            entities.push(e);
        }
        for wd in &r.desc.wheels {
            let mut e = SceneEntity {
                frame_id: format!("{}/{}", r.name, wd.link),
                id: format!("{}/{}", r.name, wd.link),
                frame_locked: true,
                ..Default::default()
            };
            // Cylinder along the axle, with a stripe so spin is visible.
            let rot = DQuat::from_rotation_arc(DVec3::Z, wd.axis);
            let f = Frame {
                rot,
                pos: DVec3::ZERO,
            };
            primitive(
                &mut e,
                &f,
                &Geometry::Cylinder {
                    radius: wd.radius,
                    length: wd.width,
                },
                colour(0.1, 0.1, 0.1),
            );
            let stripe = Frame {
                rot: DQuat::IDENTITY,
                pos: DVec3::new(0.0, 0.0, wd.radius * 0.6),
            };
            primitive(
                &mut e,
                &stripe,
                &Geometry::Box([0.02, wd.width * 1.02, wd.radius * 0.8]),
                colour(0.9, 0.9, 0.2),
            );
            entities.push(e);
        }
    }
    entities.extend(obstacles(w));
    entities.extend(leaders(w));
    SceneUpdate {
        deletions: vec![],
        entities,
    }
}

/// Vertices per side of the scene's terrain mesh at most: enough to see,
/// small enough to open fast (formation_bumps' 481 x 481 grid was a 21 MB
/// scene message; at 128 it is ~1.5 MB, a coloured vertex costing ~90 B).
pub(super) const MESH_SIDE: usize = 128;
/// Vertices per side a coarse grid is resampled to when it carries several
/// surfaces, so that their regions show (a flat grid has 2 x 2 nodes).
pub(super) const SURFACE_MESH_SIDE: usize = 128;

/// Coordinates (m) of the mesh vertices along one axis of a grid of `n`
/// nodes from `x0` at spacing `dx`: the nodes themselves when there are at
/// most [`MESH_SIDE`] (and no surfaces to show between them), else evenly
/// spaced points over the same extent, both ends included.
fn mesh_axis(x0: f64, dx: f64, n: usize, surfaces: bool) -> Vec<f64> {
    let m = if n > MESH_SIDE {
        MESH_SIDE
    } else if surfaces && n < SURFACE_MESH_SIDE {
        SURFACE_MESH_SIDE
    } else {
        n
    };
    if m == n {
        return (0..n).map(|j| x0 + j as f64 * dx).collect();
    }
    let span = (n.max(2) - 1) as f64 * dx;
    (0..m)
        .map(|j| x0 + span * j as f64 / (m - 1) as f64)
        .collect()
}
