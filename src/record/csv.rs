//! Optional CSV time series: one row per record tick and robot.

use std::io::Write;
use std::path::Path;

use crate::metrics::BodyState;
use crate::sim::World;

/// Streams the time series to a CSV file.
pub struct CsvWriter {
    out: std::io::BufWriter<std::fs::File>,
}

impl CsvWriter {
    /// Create the file and write the header (wheel columns for the widest robot).
    pub fn create(path: &Path, w: &World) -> std::io::Result<Self> {
        let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
        let nw = w.robots.iter().map(|r| r.wheels.len()).max().unwrap_or(0);
        write!(
            out,
            "t,robot,x,y,z,roll,pitch,yaw,vx,vy,speed,yaw_rate,pivot"
        )?;
        for k in 0..nw {
            for c in [
                "slip",
                "slip_angle",
                "fx",
                "fy",
                "fz",
                "sinkage",
                "torque",
                "omega",
                "surface",
            ] {
                write!(out, ",w{k}_{c}")?;
            }
        }
        writeln!(out)?;
        Ok(Self { out })
    }

    /// Write the rows of the current tick.
    pub fn record(&mut self, w: &World) -> std::io::Result<()> {
        for (k, r) in w.robots.iter().enumerate() {
            let b = BodyState::of(w, k);
            write!(
                self.out,
                "{:.4},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
                w.time(),
                r.name,
                b.position[0],
                b.position[1],
                b.position[2],
                b.rpy[0],
                b.rpy[1],
                b.rpy[2],
                b.velocity_body[0],
                b.velocity_body[1],
                b.speed,
                b.yaw_rate,
                b.pivot.first().copied().unwrap_or(0.0)
            )?;
            for x in &r.wheels {
                let o = &x.out;
                write!(
                    self.out,
                    ",{:.6},{:.6},{:.5},{:.5},{:.5},{:.7},{:.5},{:.5},{}",
                    o.slip,
                    o.slip_angle,
                    o.fx,
                    o.fy,
                    o.fz,
                    o.sinkage,
                    o.torque,
                    o.omega,
                    w.terrain.surfaces.names[o.surface as usize]
                )?;
            }
            writeln!(self.out)?;
        }
        Ok(())
    }

    /// Flush to disk.
    pub fn finish(mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}
