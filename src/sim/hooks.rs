//! Collider tags and the contact-pair filter that keeps wheels off the
//! terrain and robots off themselves. Tags live in `user_data` (not
//! collision groups, which run out at 32 robots).

use rapier3d::prelude::*;

use rapier3d::glamx::DVec3;

use crate::terrain::{BlockMax, HeightGrid};

/// What a collider is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(super) enum Role {
    /// The terrain heightfield.
    Terrain = 1,
    /// A static obstacle.
    Obstacle = 2,
    /// A robot's chassis part (touches terrain, obstacles, other robots).
    Chassis = 3,
    /// A wheel or caster (touches obstacles and other robots, never terrain).
    Wheel = 4,
}

/// Collision groups of the terrain: group 1, meeting everything.
pub(super) const TERRAIN_GROUPS: InteractionGroups =
    InteractionGroups::new(Group::GROUP_1, Group::ALL, InteractionTestMode::And);

/// Collision groups of wheels and casters: group 2, meeting all but the
/// terrain. The tyre model, not a rigid contact, carries a wheel on the
/// ground, and the pair filter would drop a wheel-terrain pair anyway; the
/// groups keep rapier's broad phase from making the pair at all (the
/// terrain's box holds every wheel, so it would otherwise be one pair per
/// wheel, made, filtered and kept in the narrow phase every step). Groups
/// are fixed at insertion: changing them, unlike disabling a collider,
/// leaves the body's mass properties alone.
pub(super) const WHEEL_GROUPS: InteractionGroups = InteractionGroups::new(
    Group::GROUP_2,
    Group::ALL.difference(Group::GROUP_1),
    InteractionTestMode::And,
);

/// Pack role and robot index into collider user data.
pub(super) fn tag(role: Role, robot: u32) -> u128 {
    (role as u128) | ((robot as u128) << 8)
}

fn untag(data: u128) -> (u8, u32) {
    ((data & 0xff) as u8, (data >> 8) as u32)
}

/// The pair filter. It also drops chassis-terrain pairs while the chassis
/// is clearly above the ground under it, which saves rapier's narrow phase
/// (box against heightfield triangles) for the common case of a robot on its
/// wheels.
#[derive(Debug, Clone)]
pub(crate) struct ContactFilter {
    /// Terrain block maxima.
    pub terrain: BlockMax,
    /// The terrain grid (its nodes are the heightfield's vertices).
    pub grid: HeightGrid,
}

/// Most grid nodes the box test visits before it falls back to the block maxima.
const MAX_NODES: usize = 1024;

impl ContactFilter {
    /// Whether a chassis collider is certainly clear of the terrain.
    fn clear_of_terrain(&self, co: &Collider) -> bool {
        let a = co.compute_aabb();
        let top = self
            .terrain
            .max_over(a.mins.x, a.maxs.x, a.mins.y, a.maxs.y);
        if a.mins.z > top + CLEARANCE {
            return true;
        }
        // A box tilted with the ground (on a slope, over bumps) has its AABB
        // bottom below the terrain's maximum yet may be clear of it. The
        // heightfield is linear on triangles whose vertices are the grid
        // nodes, and the box's bottom-face plane, extended, lies at or below
        // the box everywhere under it: so if every node under the footprint
        // (grown by a cell) is below that plane by the clearance, no triangle
        // reaches the box.
        let Some(cuboid) = co.shape().as_cuboid() else {
            return false;
        };
        let g = &self.grid;
        let pose = co.position();
        let rot = pose.rotation;
        let half = cuboid.half_extents;
        let centre = pose.translation;
        let axes = [rot * DVec3::X, rot * DVec3::Y, rot * DVec3::Z];
        let (k, sign) = (0..3)
            .flat_map(|k| [(k, 1.0), (k, -1.0)])
            .min_by(|x, y| (axes[x.0].z * x.1).total_cmp(&(axes[y.0].z * y.1)))
            .expect("six faces");
        let n = axes[k] * sign;
        if n.z > -0.3 {
            return false; // box on its side: leave it to rapier
        }
        let c = centre + n * half[k];
        let j0 = (((a.mins.x - g.x0) / g.dx).floor() - 1.0).max(0.0) as usize;
        let j1 = ((((a.maxs.x - g.x0) / g.dx).ceil() + 1.0).max(0.0) as usize).min(g.cols - 1);
        let i0 = (((a.mins.y - g.y0) / g.dy).floor() - 1.0).max(0.0) as usize;
        let i1 = ((((a.maxs.y - g.y0) / g.dy).ceil() + 1.0).max(0.0) as usize).min(g.rows - 1);
        if j0 > j1 || i0 > i1 || (j1 - j0 + 1) * (i1 - i0 + 1) > MAX_NODES {
            return false;
        }
        for i in i0..=i1 {
            for j in j0..=j1 {
                let (x, y) = (g.x0 + j as f64 * g.dx, g.y0 + i as f64 * g.dy);
                let plane = c.z - (n.x * (x - c.x) + n.y * (y - c.y)) / n.z;
                if g.at(i, j) > plane - CLEARANCE {
                    return false;
                }
            }
        }
        true
    }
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
        if let Some(c) = chassis
            && self.clear_of_terrain(&cx.colliders[c])
        {
            return None;
        }
        Some(SolverFlags::COMPUTE_RIGID_IMPULSES)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::DQuat;

    fn filter(grid: HeightGrid) -> ContactFilter {
        ContactFilter {
            terrain: BlockMax::new(&grid),
            grid,
        }
    }

    fn boxed(centre: [f64; 3], pitch: f64) -> Collider {
        ColliderBuilder::cuboid(0.25, 0.18, 0.05)
            .position(Pose::from_parts(
                Vector::from_array(centre),
                DQuat::from_rotation_y(pitch),
            ))
            .build()
    }

    #[test]
    fn wheels_meet_all_but_the_terrain() {
        let obstacle = InteractionGroups::all();
        assert!(!WHEEL_GROUPS.test(TERRAIN_GROUPS));
        assert!(WHEEL_GROUPS.test(WHEEL_GROUPS), "another robot's wheel");
        assert!(WHEEL_GROUPS.test(obstacle), "an obstacle or a chassis");
        assert!(TERRAIN_GROUPS.test(obstacle), "a chassis on the ground");
    }

    #[test]
    fn a_box_parallel_to_a_slope_above_it_is_clear_and_one_touching_it_is_not() {
        // Plane z = 0.3 x, 5 cm grid; box pitched to match (nose up is -pitch about y).
        let n = 81;
        let h: Vec<f64> = (0..n * n)
            .map(|k| 0.3 * (-2.0 + 4.0 * (k % n) as f64 / (n - 1) as f64))
            .collect();
        let f = filter(HeightGrid::centred(n, n, 4.0, 4.0, h));
        let pitch = -(0.3f64).atan();
        // Bottom face 7.5 cm above the slope, measured along the normal.
        let lift = (0.075 + 0.05) / (0.3f64).atan().cos();
        let clear = boxed([0.0, 0.0, lift], pitch);
        assert!(
            clear.compute_aabb().mins.z < f.terrain.max_over(-0.3, 0.3, -0.2, 0.2),
            "AABB alone would not cull"
        );
        assert!(
            f.clear_of_terrain(&clear),
            "parallel box 7.5 cm above the slope is clear"
        );
        // The same box 1 cm above the slope must keep its contact pair.
        let low = boxed([0.0, 0.0, ((0.01 + 0.05) / (0.3f64).atan().cos())], pitch);
        assert!(!f.clear_of_terrain(&low));
        // A single spike under the box keeps the pair too.
        let mut g = f.grid.clone();
        let (i, j) = (n / 2, n / 2 + 2);
        g.heights[i * n + j] += 0.07;
        assert!(
            !filter(g).clear_of_terrain(&clear),
            "a node poking up under the box is seen"
        );
    }
}
