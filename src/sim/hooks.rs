//! Collider tags and the contact-pair filter that keeps wheels off the
//! terrain and robots off themselves. Tags live in `user_data` (not
//! collision groups, which run out at 32 robots).

use rapier3d::prelude::*;

use crate::terrain::BlockMax;

/// What a collider is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Role {
    /// The terrain heightfield.
    Terrain = 1,
    /// A static obstacle.
    Obstacle = 2,
    /// A robot's chassis part (touches terrain, obstacles, other robots).
    Chassis = 3,
    /// A wheel or caster (touches obstacles and other robots, never terrain).
    Wheel = 4,
}

/// Pack role and robot index into collider user data.
pub fn tag(role: Role, robot: u32) -> u128 {
    (role as u128) | ((robot as u128) << 8)
}

fn untag(data: u128) -> (u8, u32) {
    ((data & 0xff) as u8, (data >> 8) as u32)
}

/// The pair filter. It also drops chassis-terrain pairs while the chassis
/// is clearly above the ground under it, which saves rapier's narrow phase
/// (box against heightfield triangles) for the common case of a robot on its
/// wheels.
#[derive(Debug, Default, Clone)]
pub struct ContactFilter {
    /// Terrain block maxima.
    pub terrain: BlockMax,
}

/// Clearance above which a chassis part cannot be in contact with the terrain, m
/// (well above rapier's prediction distance of a few mm).
const CLEARANCE: f64 = 0.02;

impl PhysicsHooks for ContactFilter {
    fn filter_contact_pair(&self, cx: &PairFilterContext) -> Option<SolverFlags> {
        let (r1, i1) = untag(cx.colliders[cx.collider1].user_data);
        let (r2, i2) = untag(cx.colliders[cx.collider2].user_data);
        let robot = |r: u8| r == Role::Chassis as u8 || r == Role::Wheel as u8;
        if robot(r1) && robot(r2) && i1 == i2 {
            return None;
        }
        let wheel_terrain = |a: u8, b: u8| a == Role::Wheel as u8 && b == Role::Terrain as u8;
        if wheel_terrain(r1, r2) || wheel_terrain(r2, r1) {
            return None;
        }
        let chassis = if r1 == Role::Chassis as u8 && r2 == Role::Terrain as u8 {
            Some(cx.collider1)
        } else if r2 == Role::Chassis as u8 && r1 == Role::Terrain as u8 {
            Some(cx.collider2)
        } else {
            None
        };
        if let Some(c) = chassis {
            let a = cx.colliders[c].compute_aabb();
            let top = self.terrain.max_over(
                a.mins.x as f64,
                a.maxs.x as f64,
                a.mins.y as f64,
                a.maxs.y as f64,
            );
            if (a.mins.z as f64) > top + CLEARANCE {
                return None;
            }
        }
        Some(SolverFlags::COMPUTE_RIGID_IMPULSES)
    }
}
