//! The force element: what the ground does to each wheel and caster, as
//! pure functions of plain values (no rapier). The simulation reads each
//! wheel's carrier from rapier into a [`WheelPose`], calls [`wheel::step`]
//! (contact patch from the height grid, slip states, the tyre or soil law,
//! the drivetrain) and writes the returned force and torque back; casters
//! the same through [`caster::step`].

pub(crate) mod caster;
pub(crate) mod contact;
pub(crate) mod wheel;

pub(crate) use contact::{RadialTyre, WheelPose};
pub(crate) use wheel::{WheelOutput, WheelSim};
