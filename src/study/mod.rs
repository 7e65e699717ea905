//! Studies: many runs of one scenario, scored side by side. A study file
//! (`spec`) is planned into a manifest of explicit runs (`manifest`), run
//! whole or by shards on any machine (`batch`), and merged into one CSV and
//! a report (`merge`; metric columns from `flatten`); `diff` compares two
//! recordings field by field; `regress` runs a suite of scenarios against
//! golden results. `table3` runs the
//! paper's Fig. 9/10 scenarios into its Table III; `compare` runs one
//! scenario per robot variant (2WD against 4WD); `sweep` runs a formation
//! scenario over seeds and moved starts; `workers` runs them side by side.

pub mod batch;
pub mod compare;
pub mod diff;
pub mod flatten;
pub mod manifest;
pub mod merge;
pub mod regress;
pub mod spec;
pub mod sweep;
pub mod table3;
pub mod workers;
