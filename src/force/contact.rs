//! Wheel-terrain contact patches from the height grid (terrasim's own force
//! element; rapier never sees a wheel touch the terrain).
//!
//! Each wheel is cut into lateral slices. For each slice a tangent-point
//! search finds the rim point deepest below the local terrain plane; its
//! penetration along the terrain normal drives that slice's share of the
//! tyre's radial spring and damper. The slices' loads give the contact point
//! (load-weighted) and normal.

use crate::math::DVec3;

use crate::terrain::{HeightGrid, SurfaceMap};

/// Pose and motion of a wheel's carrier at the wheel, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WheelPose {
    /// Wheel centre, m.
    pub centre: DVec3,
    /// Unit axle direction (points to the robot's left).
    pub axis: DVec3,
    /// Velocity of the carrier material at the wheel centre, m/s.
    pub velocity: DVec3,
    /// Angular velocity of the carrier, rad/s.
    pub angular_velocity: DVec3,
}

impl WheelPose {
    /// Carrier velocity at a world point, m/s.
    #[inline]
    pub(crate) fn velocity_at(&self, p: DVec3) -> DVec3 {
        self.velocity + self.angular_velocity.cross(p - self.centre)
    }
}

/// Radial tyre data used by the contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RadialTyre {
    /// Radius, m.
    pub radius: f64,
    /// Width, m.
    pub width: f64,
    /// Radial stiffness of the whole tyre, N/m.
    pub stiffness: f64,
    /// Radial damping of the whole tyre, N s/m.
    pub damping: f64,
    /// Number of lateral slices.
    pub slices: usize,
}

/// The contact of one wheel with the terrain.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct ContactPatch {
    /// Whether any slice touches.
    pub in_contact: bool,
    /// Contact point (load-weighted over slices), m.
    pub point: DVec3,
    /// Unit terrain normal at the contact.
    pub normal: DVec3,
    /// Unit forward (rolling) direction in the ground plane.
    pub forward: DVec3,
    /// Unit lateral direction (the axle projected into the ground plane).
    pub lateral: DVec3,
    /// Load-weighted penetration of the rim into the ground, m.
    pub penetration: f64,
    /// Normal load from the radial spring and damper, N (>= 0).
    pub normal_load: f64,
    /// Carrier velocity at the contact point along `forward`, m/s.
    pub v_long: f64,
    /// Carrier velocity at the contact point along `lateral`, m/s.
    pub v_lat: f64,
    /// Surface index under the contact point.
    pub surface: u16,
}

fn plane_dir(n: DVec3, axis: DVec3) -> DVec3 {
    // Direction in the wheel plane pointing "into" the terrain plane's normal.
    let d = n - axis * n.dot(axis);
    let l = d.length();
    if l > 1e-9 { d / l } else { DVec3::Z }
}

fn normal_of(grid: &HeightGrid, x: f64, y: f64) -> (f64, DVec3) {
    let (h, gx, gy) = grid.height_and_gradient(x, y);
    (h, DVec3::new(-gx, -gy, 1.0).normalize())
}

/// Compute a wheel's contact patch.
pub(crate) fn patch(
    grid: &HeightGrid,
    surfaces: &SurfaceMap,
    w: &WheelPose,
    t: &RadialTyre,
) -> ContactPatch {
    let n_s = t.slices.max(1);
    let (ks, cs) = (t.stiffness / n_s as f64, t.damping / n_s as f64);
    let mut load = 0.0;
    let mut p_acc = DVec3::ZERO;
    let mut n_acc = DVec3::ZERO;
    let mut d_acc = 0.0;
    let mut deepest = (f64::NEG_INFINITY, DVec3::ZERO, DVec3::Z);
    for k in 0..n_s {
        // Slice centres spread evenly across the width (midpoints of equal strips).
        let off = t.width * ((k as f64 + 0.5) / n_s as f64 - 0.5);
        let c = w.centre + w.axis * off;
        // Tangent-point search: the rim point deepest below the local terrain
        // plane, refined twice; the last lookup gives height and normal there.
        let (_, n0) = normal_of(grid, c.x, c.y);
        let p1 = c - plane_dir(n0, w.axis) * t.radius;
        let (_, n1) = normal_of(grid, p1.x, p1.y);
        let p = c - plane_dir(n1, w.axis) * t.radius;
        let (h_p, n) = normal_of(grid, p.x, p.y);
        let depth = (h_p - p.z) * n.z;
        if depth > deepest.0 {
            deepest = (depth, p, n);
        }
        if depth <= 0.0 {
            continue;
        }
        // Damper on the slice centre's approach speed, not the rim material's,
        // so wheel spin does not leak into the normal load.
        let approach = -w.velocity_at(c).dot(n);
        let f = (ks * depth + cs * approach).max(0.0);
        load += f;
        p_acc += p * f;
        n_acc += n * f;
        d_acc += depth * f;
    }
    let (point, normal, penetration) = if load > 0.0 {
        (p_acc / load, n_acc.normalize(), d_acc / load)
    } else {
        (deepest.1, deepest.2, deepest.0.max(0.0))
    };
    // The axle projected into the ground plane (plane_dir falls back to +z
    // only for an axle along the normal, a wheel lying flat).
    let lateral = plane_dir(w.axis, normal);
    let forward = lateral.cross(normal);
    let v = w.velocity_at(point);
    ContactPatch {
        in_contact: load > 0.0,
        point,
        normal,
        forward,
        lateral,
        penetration,
        normal_load: load,
        v_long: v.dot(forward),
        v_lat: v.dot(lateral),
        surface: surfaces.surface_at(point.x, point.y),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{SurfaceMap, SurfaceMapSpec};

    fn flat() -> (HeightGrid, SurfaceMap) {
        (
            HeightGrid::centred(2, 2, 10.0, 10.0, vec![0.0; 4]),
            SurfaceMap::new(&SurfaceMapSpec {
                default: "x".into(),
                label_image: None,
                region: vec![],
            }),
        )
    }

    #[test]
    fn flat_ground_penetration_and_load_match_the_spring() {
        let (g, s) = flat();
        let t = RadialTyre {
            radius: 0.075,
            width: 0.076,
            stiffness: 30000.0,
            damping: 300.0,
            slices: 3,
        };
        let w = WheelPose {
            centre: DVec3::new(0.0, 0.0, 0.074),
            axis: DVec3::Y,
            velocity: DVec3::new(1.0, 0.0, 0.0),
            angular_velocity: DVec3::ZERO,
        };
        let c = patch(&g, &s, &w, &t);
        // Analytic: penetration R - z = 1 mm, load k * 1 mm = 30 N.
        assert!((c.penetration - 0.001).abs() < 1e-12);
        assert!((c.normal_load - 30.0).abs() < 1e-9);
        assert!((c.forward - DVec3::X).length() < 1e-12);
        assert!((c.lateral - DVec3::Y).length() < 1e-12);
        assert!((c.v_long - 1.0).abs() < 1e-12);
    }

    #[test]
    fn tilted_wheel_only_low_side_touches() {
        let (g, s) = flat();
        let t = RadialTyre {
            radius: 0.075,
            width: 0.076,
            stiffness: 30000.0,
            damping: 0.0,
            slices: 3,
        };
        // Camber 0.1 rad: the axle's left end rises.
        let a = DVec3::new(0.0, 0.1f64.cos(), 0.1f64.sin());
        let w = WheelPose {
            centre: DVec3::new(0.0, 0.0, 0.0749),
            axis: a,
            velocity: DVec3::ZERO,
            angular_velocity: DVec3::ZERO,
        };
        let c = patch(&g, &s, &w, &t);
        // Each slice's lowest rim point is R cos(0.1) below its centre, whose
        // height is 0.0749 + off sin(0.1); only slices with depth > 0 carry load.
        let mut want = 0.0;
        for k in 0..3 {
            let off = 0.076 * ((k as f64 + 0.5) / 3.0 - 0.5);
            let d = 0.075 * 0.1f64.cos() - (0.0749 + off * 0.1f64.sin());
            if d > 0.0 {
                want += 10000.0 * d;
            }
        }
        assert!(
            (c.normal_load - want).abs() < 1e-9,
            "{} vs {}",
            c.normal_load,
            want
        );
        assert!(c.point.y < 0.0);
    }
}
