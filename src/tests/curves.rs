//! `terrasim curves` writes the paper's Fig. 3 curves as plots and CSV.

use super::common;

use terrasim::tools::curves::{CurvesRequest, curves};
use terrasim::tyre::{SoilLibrary, SurfaceLibrary};

#[test]
fn fig3_curves_are_written_and_carry_the_model_values() {
    let out = common::tmp().join("curves");
    let _ = std::fs::remove_dir_all(&out);
    let load = 10.0 * 9.81 / 4.0;
    let req = CurvesRequest {
        surfaces: vec!["robot_dry".into(), "robot_wet".into()],
        soils: vec!["lean_clay_robot".into(), "dry_sand_robot".into()],
        load,
        wheel: (0.075, 0.076),
        out: out.clone(),
    };
    let lib = SurfaceLibrary::load(&common::repo("terrain/surfaces.toml")).unwrap();
    let soils = SoilLibrary::load(&common::repo("terrain/soils.toml")).unwrap();
    let files = curves(&req, &lib, &soils).unwrap();
    assert_eq!(files.len(), 4);
    for f in &files {
        assert!(
            std::fs::metadata(f).unwrap().len() > 1000,
            "{}",
            f.display()
        );
    }
    // Peak of robot_dry's Fx in the CSV = Burckhardt closed form mu* W
    // (mu* = 0.329886 at slip 0.3563), to the 0.01 slip sampling of the CSV.
    let csv = std::fs::read_to_string(out.join("hard_fx_vs_slip.csv")).unwrap();
    let peak = csv
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("robot_dry,"))
        .map(|l| l.split(',').nth(2).unwrap().parse::<f64>().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((peak - 0.329886 * load).abs() < 1e-3 * load, "{peak}");
    // Soil CSV: lean clay's drawbar pull at slip 1, 23.3 N as
    // terrain/soils.toml states it (and tests/soil_model.rs checks against
    // an independent integration), to the stated digit: the curve drawn is
    // the model's, at the sinkage solved per slip.
    let csv = std::fs::read_to_string(out.join("soil_dp_vs_slip.csv")).unwrap();
    let last = csv
        .lines()
        .find(|l| l.starts_with("lean_clay_robot,1,"))
        .unwrap();
    let dp: f64 = last.split(',').nth(2).unwrap().parse().unwrap();
    assert!((dp - 23.3).abs() <= 0.05, "{dp}");
    // A soil that cannot carry the load is a clear error.
    let bad = CurvesRequest {
        surfaces: vec![],
        soils: vec!["snow_us".into()],
        ..req
    };
    let e = curves(&bad, &lib, &soils).unwrap_err().to_string();
    assert!(e.contains("snow_us") && e.contains("sinks"), "{e}");
}
