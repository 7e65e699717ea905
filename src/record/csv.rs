//! Optional CSV time series in a tidy layout, so that robots of different
//! variants in one run never give ragged rows: `timeseries.csv` has one row
//! per record tick and robot (body state), `wheels.csv` one row per record
//! tick, robot and wheel, the wheel named by its URDF link.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::metrics::BodyState;
use crate::sim::World;

/// The body file's columns.
pub(crate) const BODY_COLUMNS: &str = "t,robot,x,y,z,roll,pitch,yaw,vx,vy,speed,yaw_rate,pivot";
/// The wheel file's columns.
pub(crate) const WHEEL_COLUMNS: &str =
    "t,robot,wheel,slip,slip_angle,fx,fy,fz,sinkage,torque,omega,surface";

/// A text field as CSV writes it: quoted when it holds a comma, a quote or
/// a line break.
pub(crate) fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Streams the time series to the two CSV files.
pub(crate) struct CsvWriter {
    body: std::io::BufWriter<std::fs::File>,
    wheels: std::io::BufWriter<std::fs::File>,
    /// Per robot, its wheels' link names (quoted where needed).
    links: Vec<Vec<String>>,
    /// Per robot, its name (quoted where needed).
    names: Vec<String>,
}

/// Where the wheel rows of a body file `path` go: `wheels.csv` beside it
/// (keeping a `.part` suffix).
pub(crate) fn wheels_path(path: &Path) -> PathBuf {
    let part = path.extension().is_some_and(|e| e == "part");
    path.with_file_name(if part {
        "wheels.csv.part"
    } else {
        "wheels.csv"
    })
}

impl CsvWriter {
    /// Create `path` (body rows) and [`wheels_path`] of it, with headers.
    pub(crate) fn create(path: &Path, w: &World) -> std::io::Result<Self> {
        let open = |p: &Path| -> std::io::Result<std::io::BufWriter<std::fs::File>> {
            Ok(std::io::BufWriter::new(std::fs::File::create(p)?))
        };
        let mut body = open(path)?;
        let mut wheels = open(&wheels_path(path))?;
        writeln!(body, "{BODY_COLUMNS}")?;
        writeln!(wheels, "{WHEEL_COLUMNS}")?;
        Ok(Self {
            body,
            wheels,
            links: w
                .model
                .robots
                .iter()
                .map(|r| r.desc.wheels.iter().map(|d| field(&d.link)).collect())
                .collect(),
            names: w.model.robots.iter().map(|r| field(&r.name)).collect(),
        })
    }

    /// Write the rows of the current tick.
    pub(crate) fn record(&mut self, w: &World) -> std::io::Result<()> {
        let t = w.time();
        for (k, r) in w.state.robots.iter().enumerate() {
            let b = BodyState::of(w, k);
            let name = &self.names[k];
            writeln!(
                self.body,
                "{t:.4},{name},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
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
            for (x, link) in r.wheels.iter().zip(&self.links[k]) {
                let o = &x.out;
                writeln!(
                    self.wheels,
                    "{t:.4},{name},{link},{:.6},{:.6},{:.5},{:.5},{:.5},{:.7},{:.5},{:.5},{}",
                    o.slip,
                    o.slip_angle,
                    o.fx,
                    o.fy,
                    o.fz,
                    o.sinkage,
                    o.torque,
                    o.omega,
                    field(&w.model.terrain.surfaces.names[o.surface as usize])
                )?;
            }
        }
        Ok(())
    }

    /// Flush both files to disk.
    pub(crate) fn finish(mut self) -> std::io::Result<()> {
        self.body.flush()?;
        self.wheels.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_needed() {
        assert_eq!(field("front_left_wheel"), "front_left_wheel");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(
            wheels_path(Path::new("o/timeseries.csv.part")),
            Path::new("o/wheels.csv.part")
        );
        assert_eq!(
            wheels_path(Path::new("o/timeseries.csv")),
            Path::new("o/wheels.csv")
        );
    }
}
