//! A robot given in code as a `urdf_rs::Robot` must compile to the same
//! description as the strict reader gives for the same file, and be refused
//! where urdf-rs's defaults hide what the file left out.

use std::path::{Path, PathBuf};

use terrasim::robot::RobotDesc;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The `<terrasim>...</terrasim>` element of a URDF text.
fn extension(text: &str) -> &str {
    let a = text.find("<terrasim>").expect("a <terrasim> element");
    let b = text.find("</terrasim>").expect("its end") + "</terrasim>".len();
    &text[a..b]
}

fn via_urdf_rs(text: &str, origin: &Path) -> Result<RobotDesc, String> {
    let r = urdf_rs::read_from_string(text).map_err(|e| e.to_string())?;
    RobotDesc::from_urdf_rs(&r, extension(text), origin).map_err(|e| e.to_string())
}

#[test]
fn both_readers_give_the_same_description_of_the_shipped_robots() {
    for name in ["robot.urdf", "robot_2wd.urdf"] {
        let path = repo(name);
        let text = std::fs::read_to_string(&path).unwrap();
        let strict = RobotDesc::load(&path).unwrap();
        let other = via_urdf_rs(&text, &path).unwrap();
        // Every field: bodies (frames, masses, inertias, shapes), wheels,
        // pivots (limits, damping), casters, tyre and drivetrain data.
        assert_eq!(other, strict, "{name}");
        assert!(
            other.wheels.len() >= 2 && other.total_mass() > 9.99,
            "{name}"
        );
    }
}

#[test]
fn what_urdf_rs_defaults_is_refused_as_the_file_would_be() {
    let path = repo("robot.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    // A pivot whose <limit> is gone: urdf-rs reads lower = upper = 0, which
    // is "no limit", not a pivot locked at 0.
    let pivot = text
        .find("<joint name=\"rear_pivot\"")
        .expect("pivot joint");
    let limit = pivot + text[pivot..].find("<limit").expect("its limit");
    let end = limit + text[limit..].find("/>").unwrap() + 2;
    let no_limit = format!("{}{}", &text[..limit], &text[end..]);
    assert!(RobotDesc::load(&path).is_ok());
    let e = via_urdf_rs(&no_limit, &path).unwrap_err();
    assert!(e.contains("rear_pivot") && e.contains("no <limit"), "{e}");
    // A wheel's <inertial> gone: urdf-rs reads zero mass and inertia,
    // which is "no inertial", and a wheel needs one (its spin inertia).
    let wheel = text
        .find("<link name=\"front_left_wheel\"")
        .expect("wheel link");
    let inertial = wheel + text[wheel..].find("<inertial>").unwrap();
    let end = inertial + text[inertial..].find("</inertial>").unwrap() + "</inertial>".len();
    let massless = format!("{}{}", &text[..inertial], &text[end..]);
    let e = via_urdf_rs(&massless, &path).unwrap_err();
    let strict = terrasim::robot::urdf::parse(&massless, &path)
        .and_then(|u| RobotDesc::from_urdf(&u))
        .unwrap_err()
        .to_string();
    // Both readers refuse it for the same reason (the strict one names a line).
    assert!(
        e.contains("front_left_wheel") && e.contains("needs an <inertial>"),
        "{e}"
    );
    assert_eq!(
        e.split(": ").last(),
        strict.split(": ").last(),
        "{e} vs {strict}"
    );
    // A negative mass urdf-rs passes through is refused with the file's words.
    let negative = text.replacen("<mass value=\"7.5\"/>", "<mass value=\"-7.5\"/>", 1);
    let e = via_urdf_rs(&negative, &path).unwrap_err();
    assert!(e.contains("mass must be positive"), "{e}");
    // And a broken extension element names itself.
    let r = urdf_rs::read_from_string(&text).unwrap();
    let e = RobotDesc::from_urdf_rs(&r, "<tyre/>", &path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected a <terrasim> element"), "{e}");
}
