//! Every class of bad URDF input stops with an error naming the file and the
//! element, and the shipped robots load with the paper's totals.

use std::path::{Path, PathBuf};

use terrasim::robot::RobotDesc;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn robot_text() -> String {
    std::fs::read_to_string(repo("robot.urdf")).unwrap()
}

/// Write `text` as NAME.urdf in a scratch folder and try to load it.
fn load_text(name: &str, text: &str) -> Result<RobotDesc, String> {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf_errors");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(format!("{name}.urdf"));
    std::fs::write(&p, text).unwrap();
    RobotDesc::load(&p).map_err(|e| e.to_string())
}

/// Replace exactly one occurrence (so a typo in the test cannot silently pass).
fn mutate(from: &str, to: &str) -> String {
    let t = robot_text();
    assert_eq!(
        t.matches(from).count(),
        1,
        "pattern {from:?} must occur once"
    );
    t.replacen(from, to, 1)
}

fn expect_err(name: &str, text: &str, element: &str, words: &[&str]) {
    let e = load_text(name, text).expect_err("must fail");
    assert!(e.contains(&format!("{name}.urdf")), "names the file: {e}");
    assert!(e.contains(element), "names the element {element:?}: {e}");
    for w in words {
        assert!(
            e.to_lowercase().contains(&w.to_lowercase()),
            "mentions {w:?}: {e}"
        );
    }
}

#[test]
fn shipped_robots_match_the_paper() {
    // Ray et al. 2006, Table I: 10 kg, Izz 0.24 kg m^2 about the CoM, track 0.44,
    // wheelbase 0.35, R 0.075, width 0.076, Iw 0.005. URDF numbers are
    // rounded to 6-7 digits: tolerance 1e-4 relative.
    for (f, n_wheels, n_pivots) in [("robot.urdf", 4, 1), ("robot_2wd.urdf", 2, 0)] {
        let d = RobotDesc::load(&repo(f)).unwrap();
        assert!((d.total_mass() - 10.0).abs() < 1e-6, "{f} mass");
        let izz = d.total_inertia().z_axis.z;
        assert!((izz - 0.24).abs() / 0.24 < 1e-4, "{f} Izz {izz}");
        assert_eq!(d.wheels.len(), n_wheels);
        assert_eq!(d.pivots.len(), n_pivots);
        for w in &d.wheels {
            assert!((w.radius - 0.075).abs() < 1e-12 && (w.width - 0.076).abs() < 1e-12);
            assert!((w.spin_inertia - 0.005).abs() < 1e-12);
            assert!((w.centre.y.abs() - 0.22).abs() < 1e-12, "track 0.44");
        }
    }
    let d = RobotDesc::load(&repo("robot.urdf")).unwrap();
    // Lf = Lr: the CoM lies at mid wheelbase; wheelbase 0.35.
    assert!(d.total_com().x.abs() < 1e-6, "{}", d.total_com());
    let xs: Vec<f64> = d
        .wheels
        .iter()
        .map(|w| d.bodies[w.body].frame.pos.x + w.centre.x)
        .collect();
    assert!((xs[0] - xs[2] - 0.35).abs() < 1e-12);
    let p = &d.pivots[0];
    assert_eq!(p.name, "rear_pivot");
    let sixty = 60f64.to_radians();
    assert!((p.limits[0] + sixty).abs() < 1e-4 && (p.limits[1] - sixty).abs() < 1e-4);
    assert!((p.axis.x - 1.0).abs() < 1e-12);
}

#[test]
fn missing_file() {
    let e = RobotDesc::load(Path::new("/nonexistent/robot.urdf"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/nonexistent/robot.urdf") && e.contains("cannot read"),
        "{e}"
    );
}

#[test]
fn empty_file() {
    expect_err("empty", "  \n", "robot", &["empty"]);
}

#[test]
fn malformed_xml() {
    let t = mutate("<link name=\"rear_unit\">", "<link name=\"rear_unit\"");
    expect_err("malformed", &t, "robot", &["malformed XML"]);
}

#[test]
fn unknown_joint_type() {
    let t = mutate(
        "<joint name=\"rear_pivot\" type=\"revolute\">",
        "<joint name=\"rear_pivot\" type=\"hinge\">",
    );
    expect_err(
        "unknown_type",
        &t,
        "joint 'rear_pivot'",
        &["unknown joint type", "hinge"],
    );
}

#[test]
fn joint_names_a_missing_link() {
    let t = mutate("<child link=\"rear_unit\"/>", "<child link=\"rear_axle\"/>");
    expect_err(
        "missing_link",
        &t,
        "joint 'rear_pivot' > child",
        &["rear_axle", "does not exist"],
    );
}

#[test]
fn duplicate_link_names() {
    let t = mutate("<link name=\"rear_unit\">", "<link name=\"base_link\">");
    expect_err("duplicate_link", &t, "link 'base_link'", &["duplicate"]);
}

#[test]
fn joint_loop() {
    // Make base_link a child of rear_unit as well: two parents / a cycle.
    let t = mutate(
        "  <link name=\"front_left_wheel\">",
        "  <joint name=\"loop\" type=\"fixed\"><parent link=\"rear_unit\"/><child link=\"base_link\"/></joint>\n  <link name=\"front_left_wheel\">",
    );
    expect_err("loop", &t, "joint '", &["loop"]);
}

#[test]
fn wheel_joint_not_there() {
    let t = mutate(
        "<wheel joint=\"front_left_wheel_joint\" driven=\"true\"/>",
        "<wheel joint=\"front_left_wheel_joint_typo\" driven=\"true\"/>",
    );
    expect_err(
        "no_wheel",
        &t,
        "terrasim > wheel",
        &["front_left_wheel_joint_typo", "does not exist"],
    );
}

#[test]
fn pivot_without_limits() {
    let t = mutate(
        "<limit lower=\"-1.0472\" upper=\"1.0472\" effort=\"0\" velocity=\"100\"/>",
        "",
    );
    expect_err("no_limits", &t, "joint 'rear_pivot'", &["limit"]);
}

#[test]
fn pivot_lower_above_upper() {
    let t = mutate(
        "lower=\"-1.0472\" upper=\"1.0472\"",
        "lower=\"1.0472\" upper=\"-1.0472\"",
    );
    expect_err(
        "inverted_limits",
        &t,
        "joint 'rear_pivot'",
        &["lower", "upper"],
    );
}

#[test]
fn bad_masses() {
    for (tag, v) in [
        ("zero", "0"),
        ("negative", "-2"),
        ("nan", "nan"),
        ("inf", "inf"),
    ] {
        let t = mutate("<mass value=\"7.5\"/>", &format!("<mass value=\"{v}\"/>"));
        expect_err(
            &format!("mass_{tag}"),
            &t,
            "link 'base_link' > inertial > mass",
            &["mass"],
        );
    }
}

#[test]
fn bad_inertias() {
    for (tag, v) in [
        ("zero", "0"),
        ("negative", "-0.01"),
        ("nan", "NaN"),
        ("inf", "-inf"),
    ] {
        let t = mutate("izz=\"0.0455500\"", &format!("izz=\"{v}\""));
        expect_err(
            &format!("inertia_{tag}"),
            &t,
            "link 'base_link' > inertial > inertia",
            &[],
        );
    }
}

#[test]
fn bad_dimensions() {
    let t = robot_text();
    for (tag, v) in [
        ("zero", "0"),
        ("negative", "-0.075"),
        ("nan", "nan"),
        ("inf", "inf"),
    ] {
        // The first wheel's collision cylinder radius.
        let k = t.find("<collision>\n      <origin xyz=\"0 0 0\" rpy=\"1.5707963 0 0\"/>\n      <geometry><cylinder radius=\"0.075\"").unwrap();
        let mut s = t.clone();
        let at = k + s[k..].find("radius=\"0.075\"").unwrap();
        s.replace_range(
            at..at + "radius=\"0.075\"".len(),
            &format!("radius=\"{v}\""),
        );
        expect_err(
            &format!("dim_{tag}"),
            &s,
            "link 'front_left_wheel' > collision > geometry",
            &["radius"],
        );
    }
    let t = mutate(
        "<box size=\"0.5 0.36 0.1\"/></geometry>\n    </collision>",
        "<box size=\"0.5 0 0.1\"/></geometry>\n    </collision>",
    );
    expect_err(
        "box_zero",
        &t,
        "link 'base_link' > collision > geometry > box",
        &["size"],
    );
}

#[test]
fn zero_joint_axis() {
    let t = mutate("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>");
    expect_err("zero_axis", &t, "joint 'rear_pivot' > axis", &["zero axis"]);
}

#[test]
fn wheel_with_only_a_mesh_collision() {
    let mesh_dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("urdf_errors");
    std::fs::create_dir_all(&mesh_dir).unwrap();
    std::fs::write(mesh_dir.join("wheel.stl"), b"solid w\nendsolid w\n").unwrap();
    let t = robot_text();
    let k = t.find("<link name=\"front_left_wheel\">").unwrap();
    let a = k + t[k..].find("<collision>").unwrap();
    let b = k + t[k..].find("</collision>").unwrap() + "</collision>".len();
    let mut s = t.clone();
    s.replace_range(
        a..b,
        "<collision><geometry><mesh filename=\"wheel.stl\"/></geometry></collision>",
    );
    expect_err(
        "wheel_mesh",
        &s,
        "link 'front_left_wheel'",
        &["mesh", "cylinder"],
    );
}

#[test]
fn unresolvable_package_path() {
    let t = mutate(
        "<geometry><box size=\"0.5 0.36 0.1\"/></geometry>\n    </visual>",
        "<geometry><mesh filename=\"package://no_such_pkg/meshes/body.stl\"/></geometry>\n    </visual>",
    );
    expect_err(
        "package",
        &t,
        "link 'base_link' > visual > geometry > mesh",
        &["package://no_such_pkg", "not found"],
    );
}

#[test]
fn leftover_xacro_substitution() {
    let t = mutate(
        "<mass value=\"7.5\"/>",
        "<mass value=\"$(arg chassis_mass)\"/>",
    );
    let e = load_text("xacro", &t).unwrap_err();
    assert!(
        e.contains("xacro.urdf") && e.contains("$(arg chassis_mass)") && e.contains("xacro"),
        "{e}"
    );
    // and the line it is on
    let line = t[..t.find("$(").unwrap()].matches('\n').count() + 1;
    assert!(e.contains(&format!(":{line}:")), "{e}");
}

#[test]
fn third_party_racecar_stops_with_a_clear_error() {
    // pybullet_data's racecar: Ackermann steering hinges, which a skid-steer
    // simulator cannot drive. It must stop with an error naming the hinge.
    let p = repo("tests/data/racecar/racecar.urdf");
    let e = RobotDesc::load(&p).unwrap_err().to_string();
    assert!(e.contains("racecar.urdf"), "{e}");
    assert!(e.contains("joint 'left_steering_hinge_joint'"), "{e}");
    assert!(e.contains("steering"), "{e}");
}
