//! The run's state: everything a tick changes (rapier's sets, each robot's
//! wheel spins, slip states, holds, drive and estimator, the deformation
//! layer, the tick, the random streams, the monitor and the scores so far),
//! apart from the immutable [`super::Model`]. `Clone` is the snapshot: a
//! clone restored into its [`super::Sim`] continues bit-identically.

use std::ops::{Deref, DerefMut};

use rapier3d::prelude::*;

use super::RobotState;
use super::monitor::Monitor;
use super::scores::Scores;
use crate::terrain::ruts::RutMap;

/// One run's state at a tick ([`super::Sim::snapshot`] returns a copy,
/// [`super::Sim::restore`] puts one back).
#[derive(Clone, Debug)]
pub struct State {
    /// The model it belongs to ([`super::Model`]'s id).
    pub(crate) model_id: u64,
    /// rapier's bodies, colliders, joints, islands, broad and narrow phase.
    pub(crate) physics: Physics,
    /// Each robot's state, in model order.
    pub(crate) robots: Vec<RobotState>,
    /// What the robots have pressed into deformable soil (`None` without a
    /// deformation layer).
    pub(crate) ruts: Option<RutMap>,
    /// Ticks done.
    pub(crate) tick: u64,
    /// The seed its random streams started from.
    pub(crate) seed: u64,
    /// The run's watch over its own physics, with what it saw so far.
    pub(crate) monitor: Monitor,
    /// The run's scores so far (the summary's figures).
    pub(crate) scores: Scores,
    /// Why the run stopped (a divergence or the monitor), once it has: it
    /// steps no further.
    pub(crate) halted: Option<String>,
}

/// rapier's world, whose clone copies every set and leaves the pipelines
/// (workspace only, rapier says) fresh.
pub(crate) struct Physics(pub(crate) PhysicsWorld);

impl Clone for Physics {
    fn clone(&self) -> Self {
        let w = &self.0;
        Self(PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: w.ccd_solver.clone(),
        })
    }
}

impl std::fmt::Debug for Physics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Physics")
            .field("bodies", &self.0.bodies.len())
            .field("colliders", &self.0.colliders.len())
            .finish_non_exhaustive()
    }
}

impl Deref for Physics {
    type Target = PhysicsWorld;
    fn deref(&self) -> &PhysicsWorld {
        &self.0
    }
}

impl DerefMut for Physics {
    fn deref_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.0
    }
}
