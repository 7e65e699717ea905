//! Where each robot starts: placed on the terrain at its scenario position,
//! and checked to stand wholly on the terrain and clear of every obstacle.

use rapier3d::glamx::{DQuat, DVec3};

use crate::GRAVITY;
use crate::input::FieldError;
use crate::robot::{Frame, RobotDesc};
use crate::scenario::Scenario;
use crate::terrain::Terrain;

/// Root frame that puts a robot's wheels on the terrain at (x, y) with heading
/// `yaw`: the highest wheel contact decides, lowered by the static tyre deflection.
pub(super) fn place(desc: &RobotDesc, terrain: &Terrain, xy: [f64; 2], yaw: f64) -> Frame {
    let rot = DQuat::from_rotation_z(yaw);
    let base = DVec3::new(xy[0], xy[1], 0.0);
    // (carrier body, centre in its frame, radius) of every ground contact.
    let contacts: Vec<(usize, DVec3, f64)> = desc
        .wheels
        .iter()
        .map(|w| (w.body, w.centre, w.radius))
        .chain(desc.casters.iter().map(|c| (c.body, c.centre, c.radius)))
        .collect();
    let mut z: f64 = f64::NEG_INFINITY;
    for &(body, centre, radius) in &contacts {
        let b = &desc.bodies[body];
        let c = rot * (b.frame.pos + b.frame.rot * centre);
        let p = base + c;
        z = z.max(terrain.grid.height(p.x, p.y) + radius - c.z);
    }
    let contacts = contacts.len() as f64;
    let deflection = desc.total_mass() * GRAVITY / (contacts * desc.tyre.radial_stiffness);
    Frame {
        rot,
        pos: DVec3::new(xy[0], xy[1], z - deflection),
    }
}

/// The points of a robot that must stand on the terrain, in its root frame:
/// (link, point, radius) for every wheel and caster centre (a radius each
/// way) and every corner of a collision box.
fn footprint(desc: &RobotDesc) -> Vec<(String, DVec3, f64)> {
    let contact = |link: &str, body: usize, centre: DVec3, radius: f64| {
        let b = &desc.bodies[body];
        (link.to_string(), b.frame.pos + b.frame.rot * centre, radius)
    };
    let mut points: Vec<(String, DVec3, f64)> = desc
        .wheels
        .iter()
        .map(|w| contact(&w.link, w.body, w.centre, w.radius))
        .chain(
            desc.casters
                .iter()
                .map(|c| contact(&c.link, c.body, c.centre, c.radius)),
        )
        .collect();
    for b in &desc.bodies {
        for sh in &b.collisions {
            if let crate::robot::urdf::Geometry::Box(size) = sh.geometry {
                let f = b.frame.mul(&sh.frame);
                for corner in 0..4 {
                    let sx = if corner & 1 == 0 { -0.5 } else { 0.5 };
                    let sy = if corner & 2 == 0 { -0.5 } else { 0.5 };
                    let p = f.pos + f.rot * DVec3::new(sx * size[0], sy * size[1], 0.0);
                    points.push((b.name.clone(), p, 0.0));
                }
            }
        }
    }
    points
}

/// A robot's start must put all of it on the terrain and clear of every
/// obstacle: an error naming `robot[k].position` otherwise.
pub(super) fn check_start(
    s: &Scenario,
    k: usize,
    desc: &RobotDesc,
    root: &Frame,
    terrain: &Terrain,
) -> Result<(), FieldError> {
    let g = &terrain.grid;
    let (x0, y0) = (g.x0, g.y0);
    let (x1, y1) = (x0 + g.size_x(), y0 + g.size_y());
    let err = |expected: String| {
        crate::input::Check::new(&s.file).err(format!("robot[{k}].position"), expected)
    };
    // How far the robot reaches from its position, m.
    let mut reach: f64 = 0.0;
    for (name, p, radius) in &footprint(desc) {
        let w = root.pos + root.rot * *p;
        reach = reach.max((w.x - root.pos.x).hypot(w.y - root.pos.y) + radius);
        let inside =
            w.x - radius >= x0 && w.x + radius <= x1 && w.y - radius >= y0 && w.y + radius <= y1;
        if !inside {
            return Err(err(format!(
                "a start with the whole robot on the terrain (x {x0}..{x1}, y {y0}..{y1} m); \
                 `{name}` of {} would stand at ({:.2}, {:.2})",
                desc.file.display(),
                w.x,
                w.y
            )));
        }
    }
    for (i, o) in s.obstacle.iter().enumerate() {
        let (clear, _) = o.footprint().clearance([root.pos.x, root.pos.y]);
        if clear < reach {
            return Err(err(format!(
                "a start clear of every obstacle: the robot reaches {reach:.2} m from its \
                 position, obstacle[{i}] is {clear:.2} m from it"
            )));
        }
    }
    Ok(())
}
