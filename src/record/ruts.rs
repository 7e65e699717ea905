//! `/ruts`: the deformation layer as Foxglove sees it, a
//! `foxglove.SceneUpdate` once per simulated second with the tiles whose
//! ruts changed since the last one (entity `ruts/I_J` per tile, replaced
//! in place), so the 3D panel shows the ruts growing behind the wheels.
//! A tile is its touched nodes as vertices, 2 mm above the pristine
//! ground, coloured from sand (no rut) to dark brown ([`FULL_DEPTH`] and
//! deeper), joined into quads where all four corners are touched.

use std::collections::HashMap;

use foxglove::messages::{Color, Point3, SceneEntity, SceneUpdate, TriangleListPrimitive};

use super::scene::{colour, pose};
use crate::robot::Frame;
use crate::terrain::Terrain;
use crate::terrain::ruts::{RutMap, TILE, TileKey};

/// Per tile, the version last sent.
pub(crate) type Sent = HashMap<TileKey, u64>;

/// The topic.
pub(crate) const TOPIC: &str = "/ruts";

/// Simulated time between updates, ns.
pub(crate) const PERIOD_NS: u64 = 1_000_000_000;

/// Rut depth drawn darkest, m.
pub(crate) const FULL_DEPTH: f64 = 0.02;

fn shade(depth: f64) -> Color {
    let f = (depth / FULL_DEPTH).clamp(0.0, 1.0);
    let mix = |a: f64, b: f64| a + (b - a) * f;
    colour(mix(0.95, 0.35), mix(0.85, 0.2), mix(0.55, 0.05))
}

fn tile_entity(t: &Terrain, ruts: &RutMap, key: TileKey) -> SceneEntity {
    let h = ruts.spacing();
    let nodes = ruts.tile_nodes(key);
    // Index of each touched node by its place in the tile.
    let (i0, j0) = (key.0 as i64 * TILE as i64, key.1 as i64 * TILE as i64);
    let mut at: HashMap<(i64, i64), u32> = HashMap::with_capacity(nodes.len());
    let mut points = Vec::with_capacity(nodes.len());
    let mut colors = Vec::with_capacity(nodes.len());
    let mut places = Vec::with_capacity(nodes.len());
    for (k, [x, y, d]) in nodes.iter().copied().enumerate() {
        let (i, j) = ((x / h).round() as i64 - i0, (y / h).round() as i64 - j0);
        at.insert((i, j), k as u32);
        places.push((i, j));
        points.push(Point3 {
            x,
            y,
            z: t.grid.height(x, y) + 0.002,
        });
        colors.push(shade(d));
    }
    // Quads in the nodes' own (row by row) order, so the same run gives
    // the same bytes.
    let mut indices = Vec::new();
    for &(i, j) in &places {
        let corner = |di: i64, dj: i64| at.get(&(i + di, j + dj)).copied();
        if let (Some(a), Some(b), Some(c), Some(d)) =
            (corner(0, 0), corner(1, 0), corner(0, 1), corner(1, 1))
        {
            indices.extend_from_slice(&[a, b, c, b, d, c]);
        }
    }
    SceneEntity {
        frame_id: "world".into(),
        id: format!("ruts/{}_{}", key.0, key.1),
        frame_locked: true,
        triangles: vec![TriangleListPrimitive {
            pose: Some(pose(&Frame::IDENTITY)),
            points,
            colors,
            indices,
            ..Default::default()
        }],
        ..Default::default()
    }
}

/// The update of the tiles changed since `seen`; None when none did.
pub(crate) fn update(t: &Terrain, ruts: Option<&RutMap>, seen: &mut Sent) -> Option<SceneUpdate> {
    let ruts = ruts?;
    let changed = ruts.changed(seen);
    if changed.is_empty() {
        return None;
    }
    Some(SceneUpdate {
        deletions: vec![],
        entities: changed
            .into_iter()
            .map(|k| tile_entity(t, ruts, k))
            .collect(),
    })
}
