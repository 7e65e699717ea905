//! How a formation run is scored (docs/formation.md defines each figure): distance
//! to the leader h(t), settling time, overshoot, peak speed, the closest
//! approach to another robot, and the final formation error. Streamed sample
//! by sample during a run ([`FormationTracker`], memory flat in run length),
//! or computed from a recorded [`History`] ([`score`]) so a run can be
//! rescored without being rerun.

use serde::Serialize;

use super::History;
use crate::control::Leader;
use crate::scenario::{FormationSpec, MetricsSpec};

/// One robot's scores.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct RobotMetrics {
    /// Robot name.
    pub name: String,
    /// Time from which |h - h0| stays within the settle band to the end, s;
    /// `None`: never settled.
    pub settling_s: Option<f64>,
    /// max(0, h0 - min h): how far it went past the well towards the leader, m.
    pub overshoot_m: f64,
    /// How far it went past the well along its approach, m: h0 less the
    /// least distance left to its leader measured along the line from its
    /// start to the leader at the start (the way it came in), never below
    /// 0. Unlike `overshoot_m` it goes on growing past h0 when the robot
    /// runs through the leader's point and beyond, as Table III's 15.7 m
    /// with h0 = 10 m must (the centre robot's straight run in). A robot
    /// whose place on the ring lies beside or beyond the leader along its
    /// approach (the flanking robots of a symmetric ring) counts that
    /// place too: h0 for one beside the leader.
    pub overshoot_along_m: f64,
    /// Peak ground speed, m/s.
    pub peak_speed_mps: f64,
    /// Smallest distance to the nearest leader, m.
    pub min_h_m: f64,
    /// Final distance to the nearest leader, m.
    pub final_h_m: f64,
    /// Smallest root-to-root distance to any other robot over the recorded
    /// samples, m (`None` alone).
    pub min_robot_distance_m: Option<f64>,
}

/// A whole run's scores.
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct FormationMetrics {
    /// Settle band used, m.
    pub settle_band_m: f64,
    /// Well radius h0, m.
    pub h0_m: f64,
    /// Inter-robot rest distance d0, m.
    pub d0_m: f64,
    /// Per robot, in scenario order.
    pub robots: Vec<RobotMetrics>,
    /// At the end: RMS over robots of |h - h0| plus RMS over pairs of
    /// |r_ij - d0|, m.
    pub formation_error_m: f64,
}

/// Distance from `p` to the nearest leader at time `t`, m.
fn leader_distance(leaders: &[Leader], p: [f64; 2], t: f64) -> f64 {
    nearest_leader(leaders, p, t).0
}

/// Distance from `p` to the nearest leader at time `t` (m), and where that
/// leader is.
fn nearest_leader(leaders: &[Leader], p: [f64; 2], t: f64) -> (f64, [f64; 2]) {
    leaders
        .iter()
        .map(|l| {
            let c = l.position(t);
            ((p[0] - c[0]).hypot(p[1] - c[1]), c)
        })
        .fold((f64::INFINITY, [f64::NAN; 2]), |a, b| {
            if b.0 < a.0 { b } else { a }
        })
}

/// h(t) of robot `k`: its distance to the nearest leader at each sample, m.
pub fn leader_distances(h: &History, f: &FormationSpec, k: usize) -> Vec<f64> {
    let leaders = f.leaders();
    let r = &h.robots[k];
    (0..h.t.len())
        .map(|i| leader_distance(&leaders, [r.x[i], r.y[i]], h.t[i]))
        .collect()
}

/// Score robots `robots` (indices into the history) of a run, from its
/// recorded samples (the same figures a [`FormationTracker`] streams).
pub fn score(
    h: &History,
    f: &FormationSpec,
    m: &MetricsSpec,
    robots: &[usize],
) -> FormationMetrics {
    let names: Vec<String> = h.robots.iter().map(|r| r.name.clone()).collect();
    let mut tracker = FormationTracker::new(f, m, robots, &names);
    let mut xy = vec![[0.0; 2]; h.robots.len()];
    let mut speed = vec![0.0; h.robots.len()];
    for i in 0..h.t.len() {
        for (k, r) in h.robots.iter().enumerate() {
            xy[k] = [r.x[i], r.y[i]];
            speed[k] = r.speed[i];
        }
        tracker.sample(h.t[i], &xy, &speed);
    }
    tracker.finish()
}

/// One robot's running scores.
#[derive(Clone, Debug)]
struct Track {
    name: String,
    settling_s: Option<f64>,
    /// No in-band sample since the last one outside the band (or the start).
    waiting: bool,
    min_h: f64,
    /// Unit direction from the start to the nearest leader there.
    approach: Option<[f64; 2]>,
    /// Least distance left to the leader along `approach` so far, m.
    min_along: f64,
    peak_speed: f64,
    final_h: f64,
    min_robot: Option<f64>,
}

/// The formation scores of a run, updated sample by sample, so they cost
/// the same memory for a minute as for a day. Fed the record samples, it
/// gives exactly the figures [`score`] computes from a full history.
#[derive(Clone, Debug)]
pub struct FormationTracker {
    leaders: Vec<Leader>,
    h0: f64,
    d0: f64,
    band: f64,
    team: Vec<usize>,
    tracks: Vec<Track>,
    /// Positions of the whole world's robots at the latest sample, m.
    last_xy: Option<Vec<[f64; 2]>>,
}

impl FormationTracker {
    /// Score the robots `team` (indices into the world's robots, whose
    /// names are `names`).
    pub fn new(f: &FormationSpec, m: &MetricsSpec, team: &[usize], names: &[String]) -> Self {
        Self {
            leaders: f.leaders(),
            h0: f.leader_well.rest,
            d0: f.pair_well.rest,
            band: m.settle_band,
            team: team.to_vec(),
            tracks: team
                .iter()
                .map(|&k| Track {
                    name: names[k].clone(),
                    settling_s: None,
                    waiting: true,
                    min_h: f64::INFINITY,
                    approach: None,
                    min_along: f64::INFINITY,
                    peak_speed: 0.0,
                    final_h: f64::NAN,
                    min_robot: None,
                })
                .collect(),
            last_xy: None,
        }
    }

    /// Take one sample at time `t` (s): every world robot's root position
    /// `xy` (m) and ground speed `speed` (m/s).
    pub fn sample(&mut self, t: f64, xy: &[[f64; 2]], speed: &[f64]) {
        for (tr, &k) in self.tracks.iter_mut().zip(&self.team) {
            let (d, c) = nearest_leader(&self.leaders, xy[k], t);
            let p = xy[k];
            // A robot starting on its leader has no approach: it counts no
            // distance along one.
            let u = *tr.approach.get_or_insert_with(|| {
                if d > 0.0 {
                    [(c[0] - p[0]) / d, (c[1] - p[1]) / d]
                } else {
                    [0.0; 2]
                }
            });
            if u != [0.0; 2] {
                let along = (c[0] - p[0]) * u[0] + (c[1] - p[1]) * u[1];
                tr.min_along = tr.min_along.min(along);
            }
            // The first in-band sample after the last one outside the
            // band is the settling time; a sample outside resets it.
            if (d - self.h0).abs() > self.band {
                tr.settling_s = None;
                tr.waiting = true;
            } else if tr.waiting {
                tr.settling_s = Some(t);
                tr.waiting = false;
            }
            tr.min_h = tr.min_h.min(d);
            tr.peak_speed = tr.peak_speed.max(speed[k]);
            tr.final_h = d;
            for &j in self.team.iter().filter(|&&j| j != k) {
                let r = (xy[k][0] - xy[j][0]).hypot(xy[k][1] - xy[j][1]);
                tr.min_robot = Some(tr.min_robot.map_or(r, |m: f64| m.min(r)));
            }
        }
        match &mut self.last_xy {
            Some(v) => v.copy_from_slice(xy),
            None => self.last_xy = Some(xy.to_vec()),
        }
    }

    /// The scores so far.
    pub fn finish(&self) -> FormationMetrics {
        let h0 = self.h0;
        let out: Vec<RobotMetrics> = self
            .tracks
            .iter()
            .map(|tr| RobotMetrics {
                name: tr.name.clone(),
                settling_s: tr.settling_s,
                overshoot_m: (h0 - tr.min_h).max(0.0),
                overshoot_along_m: (h0 - tr.min_along).max(0.0),
                peak_speed_mps: tr.peak_speed,
                min_h_m: tr.min_h,
                final_h_m: tr.final_h,
                min_robot_distance_m: tr.min_robot,
            })
            .collect();
        let rms = |v: &[f64]| {
            if v.is_empty() {
                0.0
            } else {
                (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
            }
        };
        let ring: Vec<f64> = out.iter().map(|r| r.final_h_m - h0).collect();
        let mut pairs = Vec::new();
        if let Some(xy) = &self.last_xy {
            for (a, &i) in self.team.iter().enumerate() {
                for &j in &self.team[a + 1..] {
                    pairs.push((xy[i][0] - xy[j][0]).hypot(xy[i][1] - xy[j][1]) - self.d0);
                }
            }
        }
        FormationMetrics {
            settle_band_m: self.band,
            h0_m: h0,
            d0_m: self.d0,
            robots: out,
            formation_error_m: rms(&ring) + rms(&pairs),
        }
    }
}

/// The metrics as a plain-text table.
pub fn describe(m: &FormationMetrics) -> String {
    let mut s = format!(
        "  formation (h0 {:.2} m, d0 {:.2} m, band {:.2} m): error {:.2} m\n",
        m.h0_m, m.d0_m, m.settle_band_m, m.formation_error_m
    );
    for r in &m.robots {
        s += &format!(
            "    {}: settled {}, overshoot {:.2} m ({:.2} m along its approach), peak {:.2} m/s, min h {:.2} m, final h {:.2} m{}\n",
            r.name,
            r.settling_s
                .map_or("never".to_string(), |t| format!("at {t:.1} s")),
            r.overshoot_m,
            r.overshoot_along_m,
            r.peak_speed_mps,
            r.min_h_m,
            r.final_h_m,
            r.min_robot_distance_m
                .map_or(String::new(), |d| format!(", closest robot {d:.2} m"))
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::RobotHistory;
    use crate::scenario::{LeaderSpec, PidSpec, WellSpec};

    fn spec() -> FormationSpec {
        let well = |rest| WellSpec {
            gain: 1.0,
            rest,
            range: 200.0,
        };
        let pid = PidSpec {
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
        };
        FormationSpec {
            leader: vec![LeaderSpec {
                path: vec![[0.0, 0.0]],
                speed: 0.0,
            }],
            leader_well: well(10.0),
            pair_well: well(5.0),
            dissipation_gain: 0.0,
            dissipation_n: 1.0,
            dissipation_m: 1.0,
            torque_per_force: 0.1,
            max_side_torque: 1.0,
            steering: pid,
            reverse_angle_deg: 100.0,
            obstacle_potential: None,
            slip_control: false,
            slip_pid: pid,
            set_point_fraction: 0.9,
            slip_min_speed: 1.0,
            estimator: Default::default(),
        }
    }

    #[test]
    fn settling_overshoot_and_formation_error_follow_their_definitions() {
        // Robot a runs in along x: h = 30, 20, 12, 8 (2 m past h0), 9.5,
        // 10.4, 10.2 -> settles at the sample after the last one outside
        // 10 +- 1 (h = 8 at t = 3): t = 4. Robot b stays at h = 25: never.
        let xs = [30.0, 20.0, 12.0, 8.0, 9.5, 10.4, 10.2];
        let h = History {
            t: (0..7).map(|i| i as f64).collect(),
            robots: vec![
                RobotHistory {
                    name: "a".into(),
                    x: xs.to_vec(),
                    y: vec![0.0; 7],
                    speed: vec![1.0, 9.0, 3.0, 0.5, 0.2, 0.1, 0.0],
                    ..Default::default()
                },
                RobotHistory {
                    name: "b".into(),
                    x: vec![0.0; 7],
                    y: vec![25.0; 7],
                    speed: vec![0.0; 7],
                    ..Default::default()
                },
            ],
            ..Default::default()
        };
        let m = score(&h, &spec(), &MetricsSpec::default(), &[0, 1]);
        let a = &m.robots[0];
        assert_eq!(a.settling_s, Some(4.0));
        assert!((a.overshoot_m - 2.0).abs() < 1e-12);
        assert_eq!(a.peak_speed_mps, 9.0);
        assert_eq!(m.robots[1].settling_s, None);
        assert_eq!(m.robots[1].overshoot_m, 0.0);
        // Closest approach: sample 3, (8, 0) to (0, 25).
        assert!((a.min_robot_distance_m.unwrap() - 8f64.hypot(25.0)).abs() < 1e-9);
        // End: h = 10.2 and 25 -> RMS(0.2, 15); pair distance 10.2 ~ 25 vs d0 5.
        let ring = ((0.2f64.powi(2) + 15f64.powi(2)) / 2.0).sqrt();
        let pair = 10.2f64.hypot(25.0) - 5.0;
        assert!((m.formation_error_m - ring - pair).abs() < 1e-9);
    }

    #[test]
    fn overshoot_along_the_approach_grows_past_h0_when_a_robot_runs_through_its_leader() {
        let run = |xs: &[f64], ys: &[f64]| {
            let n = xs.len();
            let h = History {
                t: (0..n).map(|i| i as f64).collect(),
                robots: vec![RobotHistory {
                    name: "a".into(),
                    x: xs.to_vec(),
                    y: ys.to_vec(),
                    speed: vec![1.0; n],
                    ..Default::default()
                }],
                ..Default::default()
            };
            score(&h, &spec(), &MetricsSpec::default(), &[0]).robots[0].clone()
        };
        // In along -x from x = 30 to the leader at the origin, 5.7 m
        // beyond it, then back to the well: h-based overshoot stops at h0
        // (10), the along-approach one is 15.7 as Table III counts it.
        let a = run(&[30.0, 12.0, 0.0, -5.7, -3.0, 10.0], &[0.0; 6]);
        assert!((a.overshoot_m - 10.0).abs() < 1e-12, "{a:?}");
        assert!((a.overshoot_along_m - 15.7).abs() < 1e-12, "{a:?}");
        // Stopping short of the well: no overshoot of either kind.
        let b = run(&[30.0, 15.0, 11.0], &[0.0; 3]);
        assert_eq!((b.overshoot_m, b.overshoot_along_m), (0.0, 0.0));
        // Coming in along -x and swinging round onto the ring at (0, 10),
        // beside the leader: h never goes below h0, but along its approach
        // its place is level with the leader, h0 past the well.
        let c = run(&[30.0, 12.0, 5.0, 0.0], &[0.0, 4.0, 8.7, 10.0]);
        assert!(c.overshoot_m.abs() < 1e-12, "{c:?}");
        assert!((c.overshoot_along_m - 10.0).abs() < 1e-12, "{c:?}");
        // A robot starting on its leader has no approach to count along.
        let d = run(&[0.0, 3.0], &[0.0, 0.0]);
        assert_eq!(d.overshoot_along_m, 0.0);
    }
}
