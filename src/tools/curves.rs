//! `terrasim curves`: force-slip characteristics of hard surfaces and soils
//! at the 10 kg robot's static wheel load (the paper's Fig. 3), as plots and CSV.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::plot::{Curve, PlotError, curve_plots};
use crate::tyre::{SoilLibrary, SurfaceLibrary, SurfaceLibraryError, TyreContact, WongReece};

/// Errors of `terrasim curves`.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CurvesError {
    /// A library or name is bad.
    #[error(transparent)]
    Library(#[from] SurfaceLibraryError),
    /// A plot failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// Output I/O failed.
    #[error("{file}: {source}")]
    Io {
        /// File.
        file: PathBuf,
        /// Error.
        source: std::io::Error,
    },
    /// The soil cannot carry the load.
    #[error("soil `{0}` cannot carry the wheel load {1:.1} N: the wheel sinks past its axle")]
    Sinks(String, f64),
}

/// What to draw.
#[derive(Clone, Debug)]
pub(crate) struct CurvesRequest {
    /// Hard surfaces (names in the surface library).
    pub surfaces: Vec<String>,
    /// Soils (names in the soil library).
    pub soils: Vec<String>,
    /// Wheel load, N.
    pub load: f64,
    /// Wheel radius and width, m.
    pub wheel: (f64, f64),
    /// Output folder.
    pub out: PathBuf,
}

fn write_csv(path: &Path, header: &str, curves: &[Curve]) -> Result<(), CurvesError> {
    let io = |source| CurvesError::Io {
        file: path.to_path_buf(),
        source,
    };
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    writeln!(f, "{header}").map_err(io)?;
    for c in curves {
        let name = crate::record::csv_field(&c.name);
        for (x, y) in &c.points {
            writeln!(f, "{name},{x},{y}").map_err(io)?;
        }
    }
    Ok(())
}

/// Draw the requested curves; returns the files written.
pub(crate) fn curves(
    req: &CurvesRequest,
    surfaces: &SurfaceLibrary,
    soils: &SoilLibrary,
) -> Result<Vec<PathBuf>, CurvesError> {
    std::fs::create_dir_all(&req.out).map_err(|source| CurvesError::Io {
        file: req.out.clone(),
        source,
    })?;
    let mut files = Vec::new();
    if !req.surfaces.is_empty() {
        files.extend(hard_curves(req, surfaces)?);
    }
    if !req.soils.is_empty() {
        files.extend(soil_curves(req, soils)?);
    }
    Ok(files)
}

/// Fx against slip and Fy against slip angle of every requested hard
/// surface: CSV and plots.
fn hard_curves(
    req: &CurvesRequest,
    surfaces: &SurfaceLibrary,
) -> Result<Vec<PathBuf>, CurvesError> {
    let (r, b) = req.wheel;
    let mut fx = Vec::new();
    let mut fy = Vec::new();
    for n in &req.surfaces {
        let m = &surfaces.get(n)?.model;
        let c = |slip: f64, angle: f64| {
            m.forces(&TyreContact {
                slip,
                slip_angle: angle,
                normal_load: req.load,
                radius: r,
                width: b,
                ..Default::default()
            })
        };
        fx.push(Curve::new(
            n.clone(),
            (0..=200)
                .map(|k| -1.0 + k as f64 / 100.0)
                .map(|s| (s, c(s, 0.0).fx))
                .collect(),
        ));
        fy.push(Curve::new(
            n.clone(),
            (0..=120)
                .map(|k| -30.0 + k as f64 / 2.0)
                .map(|a| (a, c(0.0, a.to_radians()).fy))
                .collect(),
        ));
    }
    write_csv(
        &req.out.join("hard_fx_vs_slip.csv"),
        "surface,slip,fx_N",
        &fx,
    )?;
    write_csv(
        &req.out.join("hard_fy_vs_slip_angle.csv"),
        "surface,slip_angle_deg,fy_N",
        &fy,
    )?;
    Ok(curve_plots(
        &req.out,
        "hard_surfaces",
        &format!("Hard surfaces at {:.1} N wheel load", req.load),
        &[
            (
                "Fx vs slip".into(),
                "slip ratio (-)".into(),
                "Fx (N)".into(),
                fx,
            ),
            (
                "Fy vs slip angle".into(),
                "slip angle (deg)".into(),
                "Fy (N)".into(),
                fy,
            ),
        ],
    )?)
}

/// Drawbar pull, torque and sinkage against slip of every requested soil
/// (Wong-Reece, sinkage solved per slip at the load): CSV and plots.
fn soil_curves(req: &CurvesRequest, soils: &SoilLibrary) -> Result<Vec<PathBuf>, CurvesError> {
    let (r, b) = req.wheel;
    let mut dp = Vec::new();
    let mut tq = Vec::new();
    let mut zs = Vec::new();
    for n in &req.soils {
        let m = WongReece::new(soils.get(n)?.clone(), r, b);
        let mut p = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..=50 {
            let s = k as f64 / 50.0;
            let z = m
                .sinkage_for_load(req.load, s)
                .ok_or_else(|| CurvesError::Sinks(n.clone(), req.load))?;
            let f = m.forces_at(z, s, 0.0);
            p.0.push((s, f.drawbar_pull));
            p.1.push((s, f.torque));
            p.2.push((s, z * 1e3));
        }
        dp.push(Curve::new(n.clone(), p.0));
        tq.push(Curve::new(n.clone(), p.1));
        zs.push(Curve::new(n.clone(), p.2));
    }
    write_csv(
        &req.out.join("soil_dp_vs_slip.csv"),
        "soil,slip,drawbar_pull_N",
        &dp,
    )?;
    write_csv(
        &req.out.join("soil_torque_vs_slip.csv"),
        "soil,slip,resistive_torque_Nm",
        &tq,
    )?;
    write_csv(
        &req.out.join("soil_sinkage_vs_slip.csv"),
        "soil,slip,sinkage_mm",
        &zs,
    )?;
    Ok(curve_plots(
        &req.out,
        "soils",
        &format!(
            "Soils (Wong-Reece) at {:.1} N wheel load, sinkage solved per slip",
            req.load
        ),
        &[
            (
                "net Fx (drawbar pull) vs slip".into(),
                "slip (-)".into(),
                "DP (N)".into(),
                dp,
            ),
            (
                "resistive torque vs slip".into(),
                "slip (-)".into(),
                "T (N m)".into(),
                tq,
            ),
            (
                "sinkage vs slip".into(),
                "slip (-)".into(),
                "sinkage (mm)".into(),
                zs,
            ),
        ],
    )?)
}
