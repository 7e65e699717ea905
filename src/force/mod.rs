//! The force element: what the ground does to each wheel and caster, as
//! pure functions of plain values (no rapier). The simulation reads each
//! wheel's carrier from rapier into a [`WheelPose`], calls [`wheel::step`]
//! (contact patch from the height grid, slip states, the tyre or soil law,
//! the drivetrain) and writes the returned force and torque back; casters
//! the same through [`caster::step`].

pub mod caster;
pub mod contact;
pub mod wheel;

pub use contact::{ContactPatch, RadialTyre, WheelPose, patch};
pub use wheel::{WheelOutput, WheelSim};
