//! The speed benchmark of the plant issue, on the peer benchmark's robot,
//! terrain and start poses (the peer benchmark's `params.py`; `terrain/terrain_256.f32` is its terrain), so figures
//! compare directly with MuJoCo's and PyBullet's: every driven wheel tracks
//! 10 rad/s with the torque capped at 0.5 N m, dt = 1 ms, 20 s simulated,
//! one simulation thread unless asked for more (`bench --threads`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::record::Recorder;
use crate::scenario::{DriveSpec, RobotSpec, Scenario};
use crate::sim::World;
use crate::terrain::{HeightFormat, HeightSource};

/// One benchmark case: a, b, c or d of the peer bench, or e (terrasim's
/// own scaling case; the peer bench has no counterpart).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Case {
    /// 1 robot on flat ground.
    A,
    /// 1 robot on terrain_256.
    B,
    /// 10 robots on terrain_256.
    C,
    /// 100 robots on flat ground.
    D,
    /// N robots on flat ground (1000 as case e), in columns of 40, 2 m
    /// apart as in d: the scaling case (`bench --scaling`: 10, 100, 1000).
    E(usize),
}

impl Case {
    /// Parse "a".."e".
    pub(crate) fn parse(s: &str) -> Option<Self> {
        match s {
            "a" => Some(Self::A),
            "b" => Some(Self::B),
            "c" => Some(Self::C),
            "d" => Some(Self::D),
            "e" => Some(Self::E(1000)),
            _ => s
                .strip_prefix('e')
                .and_then(|n| n.parse().ok())
                .filter(|&n| n > 0)
                .map(Self::E),
        }
    }

    /// Letter ("e" for 1000 robots on flat ground, "eN" for N).
    pub(crate) fn letter(self) -> String {
        match self {
            Self::A => "a".into(),
            Self::B => "b".into(),
            Self::C => "c".into(),
            Self::D => "d".into(),
            Self::E(1000) => "e".into(),
            Self::E(n) => format!("e{n}"),
        }
    }

    fn robots(self) -> usize {
        match self {
            Self::A | Self::B => 1,
            Self::C => 10,
            Self::D => 100,
            Self::E(n) => n,
        }
    }

    fn terrain(self) -> bool {
        matches!(self, Self::B | Self::C)
    }

    /// Start positions of params.start_poses.
    fn positions(self) -> Vec<[f64; 2]> {
        if let Self::E(n) = self {
            // Columns of 40 from x = -40 m (15 m of travel in 20 s).
            return (0..n)
                .map(|k| [-40.0 + 2.0 * (k / 40) as f64, -39.0 + 2.0 * (k % 40) as f64])
                .collect();
        }
        match self.robots() {
            1 => vec![[-8.0, 0.0]],
            10 => (0..10).map(|k| [-8.0, -9.0 + 2.0 * k as f64]).collect(),
            n => (0..n)
                .map(|k| [-20.0 + 2.0 * (k / 10) as f64, -9.0 + 2.0 * (k % 10) as f64])
                .collect(),
        }
    }
}

/// Result of one case.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct CaseResult {
    /// Case letter.
    pub case: String,
    /// Robot variant.
    pub robot: String,
    /// Robots simulated.
    pub robots: usize,
    /// Threads the simulation stepped on.
    #[serde(default = "one")]
    pub threads: usize,
    /// Whether MCAP recording (100 Hz) was on.
    pub recording: bool,
    /// Simulated seconds per wall second, median of the runs.
    pub rtf: f64,
    /// Each run's figure.
    pub rtf_runs: Vec<f64>,
    /// Recorded runs: the time spent recording (every `record` call and
    /// closing the file) over the rest of the run, median of the runs (0.05:
    /// recording made the run 5 % longer). Timed inside each run, so the
    /// machine's drift between runs does not enter it; what it leaves out
    /// (recording slowing the physics, the writer thread taking the
    /// simulation's core) is in [`recording_cost`]. 0 with recording off.
    #[serde(default)]
    pub recording_share: f64,
    /// Share of the step spent in terrasim's contact + tyre + drivetrain code.
    pub terrasim_share: f64,
    /// Wall time of the whole tick per robot, us: [`World::step`] only
    /// (recording, when on, is not in it), the stages below added up.
    #[serde(default)]
    pub us_per_robot_step: f64,
    /// Per robot and tick, us: sensors, estimators and controllers;
    /// terrasim's contact, tyre and drivetrain; rapier; the run's monitor.
    #[serde(default)]
    pub split_us: [f64; 4],
    /// terrasim's cost per wheel and tick, microseconds.
    pub terrasim_us_per_wheel: f64,
    /// rapier's cost per robot and tick, microseconds.
    pub rapier_us_per_robot: f64,
    /// Mean distance driven, m (an honesty figure: the robots really move).
    pub distance_mean_m: f64,
    /// Peak resident memory of the process, MB (Linux VmHWM; NaN where
    /// unknown, written as null).
    #[serde(deserialize_with = "nan_if_null")]
    pub peak_rss_mb: f64,
}

fn one() -> usize {
    1
}

/// JSON writes a NaN as null; read it back as NaN.
fn nan_if_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// Build the scenario of a case. `repo` is the repository root (for the URDFs, library and terrain).
pub(crate) fn scenario(case: Case, four_wd: bool, seconds: f64, repo: &Path) -> Scenario {
    let urdf: PathBuf = if four_wd {
        "robot.urdf".into()
    } else {
        "robot_2wd.urdf".into()
    };
    let n_driven = if four_wd { 4 } else { 2 };
    let terrain = if case.terrain() {
        HeightSource::File {
            path: "terrain/terrain_256.f32".into(),
            format: HeightFormat::RawF32,
            size: [50.0, 50.0],
            shape: Some([256, 256]),
            height_range: None,
        }
    } else if let Case::E(n) = case {
        // From x = -40 m, a column per 40 robots, 15 m of travel: on a
        // square centred on the origin.
        let x = 2.0 * (45.0 + 2.0 * n.div_ceil(40) as f64);
        HeightSource::Flat {
            size: [x.max(100.0), 100.0],
        }
    } else {
        HeightSource::Flat { size: [50.0, 50.0] }
    };
    let robots = case
        .positions()
        .into_iter()
        .enumerate()
        .map(|(k, p)| RobotSpec {
            name: format!("r{k}"),
            urdf: urdf.clone(),
            position: p,
            yaw_deg: 0.0,
            drive: DriveSpec::Speed {
                target: vec![10.0; n_driven],
                kp: 10.0,
                ki: 0.0,
                cap: 0.5,
            },
        })
        .collect();
    Scenario::built(
        &format!("bench_{}", case.letter()),
        repo.join("bench.toml"),
        "terrain/surfaces.toml".into(),
        terrain,
        "robot_dry",
        robots,
        seconds,
    )
}

/// Peak resident memory of this process so far, MB (Linux VmHWM; NaN
/// where unknown).
pub(crate) fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map_or(f64::NAN, |kb| kb / 1024.0)
}

/// How to run a case: robot variant, recording, runs (the median is
/// reported), simulated seconds and simulation threads.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Setup<'a> {
    /// Robot variant: "4wd" or "2wd".
    pub robot: &'a str,
    /// MCAP recording on.
    pub recording: bool,
    /// Runs.
    pub runs: usize,
    /// Simulated seconds per run.
    pub seconds: f64,
    /// Simulation threads.
    pub threads: usize,
}

/// Run one case `runs` times and report the median.
pub(crate) fn run_case(
    case: Case,
    setup: &Setup,
    repo: &Path,
    scratch: &Path,
) -> Result<CaseResult, crate::run::RunError> {
    let Setup {
        robot,
        recording,
        runs,
        seconds,
        threads,
    } = *setup;
    let four_wd = robot == "4wd";
    let s = scenario(case, four_wd, seconds, repo);
    let mut rtfs = Vec::new();
    let mut shares = Vec::new();
    let mut last = None;
    for k in 0..runs.max(1) {
        let mut w = World::build(&s)?;
        w.set_threads(threads)?;
        let x0: Vec<f64> = (0..w.robot_count()).map(|i| w.root_pose(i).0.x).collect();
        let path = scratch.join(format!("bench_{}_{k}.mcap", case.letter()));
        let _ = std::fs::remove_file(&path);
        let mut rec = if recording {
            Some(Recorder::create(Some(&path), None, &w)?)
        } else {
            None
        };
        let every = s.record_every();
        let ticks = s.ticks();
        let (wall, recording_s) = w.on_pool(|w| -> Result<_, crate::run::RunError> {
            let t0 = Instant::now();
            let mut recording_s = 0.0;
            for _ in 0..ticks {
                w.step()?;
                if let Some(r) = &mut rec
                    && w.state.tick.is_multiple_of(every)
                {
                    let t = Instant::now();
                    r.record(w)?;
                    recording_s += t.elapsed().as_secs_f64();
                }
            }
            if let Some(r) = rec {
                let t = Instant::now();
                r.finish()?;
                recording_s += t.elapsed().as_secs_f64();
            }
            Ok((t0.elapsed().as_secs_f64(), recording_s))
        })?;
        shares.push(recording_s / (wall - recording_s));
        let _ = std::fs::remove_file(&path);
        rtfs.push(w.time() / wall);
        let dist = (0..w.robot_count())
            .map(|i| w.root_pose(i).0.x - x0[i])
            .sum::<f64>()
            / w.robot_count() as f64;
        last = Some((
            w.profile,
            dist,
            w.state.robots.iter().map(|r| r.wheels.len()).sum::<usize>(),
            w.robot_count(),
            w.state.tick,
        ));
    }
    let (profile, dist, wheels, robots, ticks) = last.expect("one run");
    let step = profile.terrasim_s + profile.rapier_s;
    let per_robot_step = |s: f64| s / (ticks as f64 * robots as f64) * 1e6;
    Ok(CaseResult {
        case: case.letter(),
        robot: robot.into(),
        robots,
        threads,
        recording,
        rtf: median(&rtfs),
        rtf_runs: rtfs,
        recording_share: median(&shares),
        terrasim_share: profile.terrasim_s / step,
        us_per_robot_step: per_robot_step(profile.total_s()),
        split_us: [
            profile.control_s,
            profile.terrasim_s,
            profile.rapier_s,
            profile.monitor_s,
        ]
        .map(per_robot_step),
        terrasim_us_per_wheel: profile.terrasim_s / (ticks as f64 * wheels as f64) * 1e6,
        rapier_us_per_robot: profile.rapier_s / (ticks as f64 * robots as f64) * 1e6,
        distance_mean_m: dist,
        peak_rss_mb: peak_rss_mb(),
    })
}

/// Cost figures of the soil tables.
#[derive(Clone, Debug, Serialize)]
pub(crate) struct SoilFigures {
    /// Soil name.
    pub soil: String,
    /// Table build time without the disk cache, s.
    pub build_s: f64,
    /// Table load time from the disk cache, s.
    pub cached_s: f64,
    /// Cost of one tabulated force evaluation, microseconds.
    pub eval_us: f64,
    /// Cost of one series split (sinkage solve on the table), microseconds.
    pub split_us: f64,
    /// Cost of one direct Wong-Reece integration, microseconds.
    pub direct_us: f64,
}

/// Time the soil tables of one soil for a wheel of `radius` and `width`
/// (m) under `load` (N).
pub(crate) fn soil_figures(
    soil: &crate::tyre::Soil,
    radius: f64,
    width: f64,
    load: f64,
) -> SoilFigures {
    use crate::tyre::{SoilWheel, TyreContact, TyreModel};
    let t0 = Instant::now();
    let t = SoilWheel::new_uncached(soil.clone(), radius, width);
    let build_s = t0.elapsed().as_secs_f64();
    let _ = SoilWheel::new(soil.clone(), radius, width);
    let t0 = Instant::now();
    let _ = SoilWheel::new(soil.clone(), radius, width);
    let cached_s = t0.elapsed().as_secs_f64();
    let z0 = t.model.sinkage_for_load(load, 0.2).unwrap_or(0.01);
    let n = 200_000;
    let mut acc = 0.0;
    let t0 = Instant::now();
    for k in 0..n {
        let f = t.forces(&TyreContact {
            slip: (k % 97) as f64 / 97.0,
            slip_angle: (k % 13) as f64 * 0.05,
            sinkage: z0 * (0.5 + (k % 7) as f64 / 7.0),
            ..Default::default()
        });
        acc += f.fx;
    }
    let eval_us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
    let t0 = Instant::now();
    for k in 0..n {
        acc += t.sinkage(
            z0 * (1.0 + (k % 11) as f64 / 11.0) + 1e-3,
            30_000.0,
            (k % 97) as f64 / 97.0,
            Default::default(),
        );
    }
    let split_us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
    let m = 2000;
    let t0 = Instant::now();
    for k in 0..m {
        acc += t
            .model
            .forces_at(z0, (k % 97) as f64 / 97.0, 0.1)
            .drawbar_pull;
    }
    let direct_us = t0.elapsed().as_secs_f64() / m as f64 * 1e6;
    std::hint::black_box(acc);
    SoilFigures {
        soil: soil.name.clone(),
        build_s,
        cached_s,
        eval_us,
        split_us,
        direct_us,
    }
}

/// Errors of a benchmark case run in a child process.
#[derive(Debug, thiserror::Error)]
pub(crate) enum BenchError {
    /// The child could not be started.
    #[error("case {case}: cannot start {exe}: {source}")]
    Spawn {
        /// Case letter.
        case: String,
        /// The executable.
        exe: PathBuf,
        /// Error.
        source: std::io::Error,
    },
    /// The child failed.
    #[error("case {case}: {stderr}")]
    Child {
        /// Case letter.
        case: String,
        /// What it printed on stderr.
        stderr: String,
    },
    /// The child's output was not a case result.
    #[error("case {case}: unreadable result ({message})")]
    Output {
        /// Case letter.
        case: String,
        /// What was wrong.
        message: String,
    },
    /// The peer bench is not where it was said to be.
    #[error("--peer: no {script} (expected the peer bench's folder, as ../shared/peer-bench)")]
    Peer {
        /// The script looked for.
        script: PathBuf,
    },
}

/// Run one case in a child process (`exe bench --one CASE ...`, the
/// `terrasim` binary), so that its peak memory is its own and not the
/// largest case's so far. Returns the child's JSON line and its result.
pub(crate) fn run_in_child(
    exe: &Path,
    case: Case,
    setup: &Setup,
) -> Result<(String, CaseResult), BenchError> {
    let mut args = vec![
        "bench".to_string(),
        "--one".into(),
        case.letter(),
        "--robot".into(),
        setup.robot.into(),
        "--runs".into(),
        setup.runs.to_string(),
        "--seconds".into(),
        setup.seconds.to_string(),
        "--threads".into(),
        setup.threads.to_string(),
    ];
    if setup.recording {
        args.push("--record".into());
    }
    child_json(exe, &args, &case.letter())
}

/// MuJoCo beside terrasim on one case: MuJoCo run once in every round, just
/// before terrasim's runs of that round.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct PeerFigures {
    /// MuJoCo's real-time factor, the median of its rounds.
    pub mujoco_rtf: f64,
    /// terrasim (recording off) over MuJoCo: the median over rounds of the
    /// round's ratio, so that the machine's drift (+-25 % over minutes,
    /// more on a busy host) cancels in each pair.
    pub ratio: f64,
    /// MuJoCo's real-time factor per round.
    pub mujoco_runs: Vec<f64>,
}

impl PeerFigures {
    /// The figures from MuJoCo's per-round rtf and terrasim's, paired by round.
    pub(crate) fn paired(mujoco_runs: Vec<f64>, terrasim_runs: &[f64]) -> Self {
        Self {
            mujoco_rtf: median(&mujoco_runs),
            ratio: paired_ratio(terrasim_runs, &mujoco_runs),
            mujoco_runs,
        }
    }
}

/// Run a case `runs` times with recording off and `runs` times with it
/// on, alternating (off, on, off, on, ...), each run in a child process
/// of its own, so that the machine's drift (+-25 % over minutes) falls on
/// both alike; with `peer` (the peer bench's folder), MuJoCo runs once at
/// the start of every round too. Returns the JSON lines the children
/// printed, the two results (rtf the median of each one's runs; `rtf_runs`
/// paired by index) and MuJoCo's figures (None without `peer`, or for a
/// case the peer bench has not).
pub(crate) fn run_alternating(
    exe: &Path,
    case: Case,
    setup: &Setup,
    peer: Option<&Path>,
) -> Result<(Vec<String>, CaseResult, CaseResult, Option<PeerFigures>), BenchError> {
    let variants = [false, true].map(|recording| Setup {
        recording,
        ..*setup
    });
    let mut mujoco = Vec::new();
    let (lines, sets) = alternate(exe, case, &variants, || {
        if let Some(dir) = peer
            && let Some(rtf) = mujoco_rtf(dir, case, setup.robot, 1)?
        {
            mujoco.push(rtf);
        }
        Ok(())
    })?;
    let mut sets = sets.into_iter().map(|set| {
        let rtf_runs: Vec<f64> = set.iter().map(|r| r.rtf).collect();
        let shares: Vec<f64> = set.iter().map(|r| r.recording_share).collect();
        let mut last = set.into_iter().last().expect("one run at least");
        last.rtf = median(&rtf_runs);
        last.rtf_runs = rtf_runs;
        last.recording_share = median(&shares);
        last
    });
    let (off, on) = (sets.next().expect("off"), sets.next().expect("on"));
    let peer = (!mujoco.is_empty()).then(|| PeerFigures::paired(mujoco, &off.rtf_runs));
    Ok((lines, off, on, peer))
}

/// `setup.runs` rounds, each calling `before_round` and then running every
/// variant once (one run, a child process of its own) in order, so that the
/// machine's drift falls on all variants alike: the JSON lines printed, and
/// per variant its results in round order (so entry k of every variant is
/// paired).
fn alternate(
    exe: &Path,
    case: Case,
    variants: &[Setup],
    mut before_round: impl FnMut() -> Result<(), BenchError>,
) -> Result<(Vec<String>, Vec<Vec<CaseResult>>), BenchError> {
    let mut lines = Vec::new();
    let mut sets = vec![Vec::new(); variants.len()];
    let rounds = variants.first().map_or(0, |v| v.runs.max(1));
    for _ in 0..rounds {
        before_round()?;
        for (v, set) in variants.iter().zip(sets.iter_mut()) {
            let (line, r) = run_in_child(exe, case, &Setup { runs: 1, ..*v })?;
            lines.push(line);
            set.push(r);
        }
    }
    Ok((lines, sets))
}

/// What the peer bench's script prints (other fields are ignored).
#[derive(Deserialize)]
struct PeerLine {
    rtf: f64,
}

/// MuJoCo's real-time factor on `case`, measured now by the peer bench's
/// own script (`DIR/bench_mujoco.py CASE --robot ROBOT --runs RUNS`, with
/// `$TERRASIM_PYTHON` or `python3`), so that it shares the machine's state
/// with the terrasim figures beside it. None for case e (no counterpart).
pub(crate) fn mujoco_rtf(
    peer: &Path,
    case: Case,
    robot: &str,
    runs: usize,
) -> Result<Option<f64>, BenchError> {
    if matches!(case, Case::E(_)) {
        return Ok(None);
    }
    let python = std::env::var_os("TERRASIM_PYTHON").unwrap_or_else(|| "python3".into());
    let script = peer.join("bench_mujoco.py");
    if !script.is_file() {
        return Err(BenchError::Peer { script });
    }
    let args = [
        script.display().to_string(),
        case.letter(),
        "--robot".into(),
        robot.into(),
        "--runs".into(),
        runs.max(1).to_string(),
    ];
    let (_, line): (String, PeerLine) = child_json(
        Path::new(&python),
        &args,
        &format!("mujoco {}", case.letter()),
    )?;
    Ok(Some(line.rtf))
}

/// The median (the upper one of an even count); NaN for none.
pub(crate) fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.get(s.len() / 2).copied().unwrap_or(f64::NAN)
}

/// What recording costs: the median over paired runs of the wall time
/// with recording against without, minus one (0.08: 8 % longer).
pub(crate) fn recording_cost(off: &CaseResult, on: &CaseResult) -> f64 {
    // The median picks one pair, so subtracting after it is the same as before.
    paired_ratio(&off.rtf_runs, &on.rtf_runs) - 1.0
}

/// The median over rounds of `num[k] / den[k]` (pairs by index, so a
/// round's drift falls on both); NaN for none.
fn paired_ratio(num: &[f64], den: &[f64]) -> f64 {
    let ratios: Vec<f64> = num.iter().zip(den).map(|(a, b)| a / b).collect();
    median(&ratios)
}

/// A case at several thread counts, recording off: `setup.runs` rounds,
/// each running every count once in a child process of its own (so drift
/// falls on all counts alike); per count, the run with the median rtf (all
/// runs' in `rtf_runs`), and its speedup over the first count (the median
/// over rounds of the paired ratios).
pub(crate) fn run_threads(
    exe: &Path,
    case: Case,
    setup: &Setup,
    counts: &[usize],
) -> Result<Vec<(CaseResult, f64)>, BenchError> {
    let variants: Vec<Setup> = counts
        .iter()
        .map(|&threads| Setup {
            recording: false,
            threads,
            ..*setup
        })
        .collect();
    let (_, sets) = alternate(exe, case, &variants, || Ok(()))?;
    let first: Vec<f64> = sets
        .first()
        .map_or(vec![], |s| s.iter().map(|r| r.rtf).collect());
    Ok(sets
        .into_iter()
        .map(|set| {
            let rtf_runs: Vec<f64> = set.iter().map(|r| r.rtf).collect();
            let speedup = paired_ratio(&rtf_runs, &first);
            let rtf = median(&rtf_runs);
            // The run whose rtf is the median's carries the split.
            let mut mid = set
                .into_iter()
                .find(|r| r.rtf == rtf)
                .expect("the median is one of the runs");
            mid.rtf_runs = rtf_runs;
            (mid, speedup)
        })
        .collect())
}

/// Run `exe ARGS` and read the one JSON line it prints; `case` names the
/// case in errors.
pub(crate) fn child_json<T: serde::de::DeserializeOwned>(
    exe: &Path,
    args: &[String],
    case: &str,
) -> Result<(String, T), BenchError> {
    let label = || case.to_string();
    let out = std::process::Command::new(exe)
        .args(args)
        .output()
        .map_err(|source| BenchError::Spawn {
            case: label(),
            exe: exe.to_path_buf(),
            source,
        })?;
    if !out.status.success() {
        return Err(BenchError::Child {
            case: label(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let line = String::from_utf8(out.stdout).map_err(|e| BenchError::Output {
        case: label(),
        message: e.to_string(),
    })?;
    let r = serde_json::from_str(line.trim()).map_err(|e| BenchError::Output {
        case: label(),
        message: e.to_string(),
    })?;
    Ok((line, r))
}

/// The header of the bench table.
pub(crate) fn table_header(robot: &str, seconds: f64, runs: usize) -> String {
    format!(
        "terrasim bench: {robot}, dt = 1 ms, {seconds} s simulated, median of {runs} \
         (off and on alternated, a process each), one simulation thread; \
         MuJoCo (with --peer) run by the peer bench's script at the start of every round, one thread; \
         x mujoco: the median of the rounds' ratios\n\
         {:<5} {:>6} {:>9} {:>9} {:>10} {:>10} {:>8} {:>9} {:>9} {:>13} {:>13} {:>10} {:>23} {:>9} {:>8}",
        "case",
        "robots",
        "mujoco",
        "x mujoco",
        "rtf (off)",
        "rtf (rec)",
        "rec cost",
        "rec share",
        "terrasim",
        "us/wheel",
        "rapier us/rb",
        "us/rb-step",
        "ctl/tyre/rapier/mon us",
        "dist m",
        "peak MB"
    )
}

/// One row of the bench table: a case with recording off and on, and
/// MuJoCo's figure when measured ("x mujoco": terrasim's rtf with recording
/// off over MuJoCo's); "rec cost" is [`recording_cost`], "rec share" the
/// recorded runs' [`CaseResult::recording_share`].
pub(crate) fn table_row(off: &CaseResult, on: &CaseResult, peer: Option<&PeerFigures>) -> String {
    let (m, x) = match peer {
        Some(p) => (format!("{:.3}", p.mujoco_rtf), format!("{:.2}x", p.ratio)),
        None => ("-".into(), "-".into()),
    };
    format!(
        "{:<5} {:>6} {:>9} {:>9} {:>10.2} {:>10.2} {:>7.1}% {:>8.1}% {:>8.0}% {:>13.2} {:>13.2} {:>10.2} {:>23} {:>9.2} {:>8.1}",
        off.case,
        off.robots,
        m,
        x,
        off.rtf,
        on.rtf,
        100.0 * recording_cost(off, on),
        100.0 * on.recording_share,
        100.0 * off.terrasim_share,
        off.terrasim_us_per_wheel,
        off.rapier_us_per_robot,
        off.us_per_robot_step,
        off.split_us.map(|v| format!("{v:.2}")).join("/"),
        off.distance_mean_m,
        on.peak_rss_mb,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(rtf_runs: Vec<f64>) -> CaseResult {
        CaseResult {
            case: "b".into(),
            robot: "4wd".into(),
            robots: 1,
            threads: 1,
            recording: false,
            rtf: median(&rtf_runs),
            rtf_runs,
            recording_share: 0.0,
            terrasim_share: 0.3,
            us_per_robot_step: 9.0,
            split_us: [0.1, 3.6, 5.2, 0.1],
            terrasim_us_per_wheel: 1.0,
            rapier_us_per_robot: 5.0,
            distance_mean_m: 14.8,
            peak_rss_mb: 10.0,
        }
    }

    #[test]
    fn case_e_parses_any_team_size_and_keeps_every_robot_on_its_ground() {
        assert_eq!(Case::parse("e"), Some(Case::E(1000)));
        assert_eq!(Case::parse("e10"), Some(Case::E(10)));
        assert_eq!(Case::parse("e0"), None);
        assert_eq!(Case::parse("ex"), None);
        assert_eq!(Case::parse("f"), None);
        assert_eq!(Case::E(1000).letter(), "e");
        assert_eq!(Case::parse(&Case::E(37).letter()), Some(Case::E(37)));
        for n in [1, 10, 100, 1000, 4000] {
            let s = scenario(Case::E(n), true, 20.0, Path::new("."));
            assert_eq!(s.robot.len(), n);
            let crate::terrain::HeightSource::Flat { size } = s.terrain.heights else {
                panic!("case e is flat");
            };
            // Every start, and 15 m on along x (10 rad/s x 0.075 m x 20 s),
            // at least 5 m inside the ground; no two robots closer than 2 m.
            for r in &s.robot {
                let [x, y] = r.position;
                assert!(
                    x - 5.0 > -size[0] / 2.0 && x + 15.0 + 5.0 < size[0] / 2.0,
                    "{n}: x {x}"
                );
                assert!(y.abs() + 5.0 < size[1] / 2.0, "{n}: y {y}");
            }
            let p: Vec<_> = s.robot.iter().map(|r| r.position).collect();
            let g = crate::sim::neighbours::Neighbours::new(&p, 1.99);
            let mut out = Vec::new();
            for k in 0..p.len() {
                g.within(k, &mut out);
                assert!(
                    out.is_empty(),
                    "{n}: robots {k} and {out:?} closer than 2 m"
                );
            }
        }
    }

    #[test]
    fn peer_ratio_pairs_rounds_so_that_drift_cancels() {
        // The machine halves its speed in round 2: both engines slow alike,
        // and the paired ratio stays 2 where a ratio of medians would not.
        let p = PeerFigures::paired(vec![100.0, 50.0, 90.0], &[200.0, 100.0, 180.0]);
        assert_eq!(p.ratio, 2.0);
        assert_eq!(p.mujoco_rtf, 90.0);
        let q = PeerFigures::paired(vec![100.0, 50.0, 50.0], &[200.0, 100.0, 180.0]);
        assert_eq!(q.ratio, 2.0, "median of 2, 2, 3.6");
        assert_ne!(median(&[200.0, 100.0, 180.0]) / q.mujoco_rtf, 2.0);
    }

    #[test]
    fn recording_cost_pairs_runs_so_that_drift_cancels() {
        // The machine slows by half in the middle run: each recorded run
        // takes 10 % longer than the run beside it all the same.
        let off = result(vec![100.0, 50.0, 100.0]);
        let on = result(vec![100.0 / 1.1, 50.0 / 1.1, 100.0 / 1.1]);
        assert!((recording_cost(&off, &on) - 0.1).abs() < 1e-12);
        // Medians of each set alone would mix the slow run in.
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert!(recording_cost(&result(vec![]), &result(vec![])).is_nan());
    }
}
