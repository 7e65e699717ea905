//! Studies: many runs of one scenario, scored side by side. `table3` runs
//! the paper's Fig. 9/10 scenarios into its Table III; `compare` runs one
//! scenario per robot variant (2WD against 4WD); `sweep` runs a formation
//! scenario over seeds and moved starts.

pub mod compare;
pub mod sweep;
pub mod table3;
