//! Files from someone else (a recording to rerun, a regression suite, a
//! study folder, a folder to `init`) can never lead a write or a delete
//! outside the folder the user named. Each hostile file is built here; a
//! victim folder outside the output folder is checked untouched after each.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use rand::{Rng, SeedableRng};
use terrasim::record::provenance;

fn sandbox(name: &str) -> PathBuf {
    common::sandbox("contained", name)
}

/// A victim folder with a file in it, and a check that both are as made.
struct Victim(PathBuf);

impl Victim {
    fn new(root: &Path) -> Self {
        let d = root.join("victim");
        std::fs::create_dir_all(d.join("victimdir")).unwrap();
        std::fs::write(d.join("victimdir/precious.txt"), b"keep me").unwrap();
        std::fs::write(d.join("file.txt"), b"mine").unwrap();
        Self(d)
    }

    fn untouched(&self) {
        let mut found = Vec::new();
        walk(&self.0, &mut found);
        found.sort();
        assert_eq!(
            found,
            vec![
                self.0.join("file.txt"),
                self.0.join("victimdir/precious.txt")
            ],
            "files appeared in or vanished from the victim folder"
        );
        assert_eq!(std::fs::read(self.0.join("file.txt")).unwrap(), b"mine");
        assert_eq!(
            std::fs::read(self.0.join("victimdir/precious.txt")).unwrap(),
            b"keep me"
        );
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            walk(&e.path(), out);
        } else {
            out.push(e.path());
        }
    }
}

/// `terrasim ARGS` in `cwd`, with `cwd/tmp` as its temporary folder.
fn terrasim(cwd: &Path, args: &[&str]) -> Output {
    common::terrasim_in(cwd, args, &[("TMPDIR", cwd.join("tmp").as_os_str())])
}

use common::refused;

// ---------------------------------------------------------------- regress

fn suite(dir: &Path, body: &str) -> PathBuf {
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    let p = dir.join("suite.toml");
    std::fs::write(&p, body).unwrap();
    p
}

#[test]
fn a_suite_cannot_name_its_way_out_of_its_folders() {
    let root = sandbox("regress");
    let victim = Victim::new(&root);
    let here = root.join("work");
    std::fs::create_dir_all(&here).unwrap();
    // Case names that are paths: absolute, climbing, with a control character.
    let scenario = common::repo("scenarios/straight_dry.toml");
    let scenario = scenario.to_string_lossy();
    for (name, word) in [
        (
            victim.0.join("victimdir").to_string_lossy().into_owned(),
            "case[0].name",
        ),
        ("../victim/victimdir".to_string(), "case[0].name"),
        ("..".to_string(), "case[0].name"),
        ("bad\u{1b}[2Jname".to_string(), "case[0].name"),
    ] {
        let s = suite(
            &here,
            &format!(
                "golden = \"golden\"\n[[case]]\nscenario = {scenario:?}\nname = {}\nset = [\"duration=0.05\"]\n",
                toml::Value::String(name.clone())
            ),
        );
        for bless in [false, true] {
            let mut args = vec!["regress", s.to_str().unwrap()];
            if bless {
                args.push("--bless");
            }
            let e = refused(&terrasim(&here, &args), &[word]);
            assert!(
                !e.contains('\u{1b}'),
                "an escape reached the terminal: {e:?}"
            );
            victim.untouched();
        }
    }
    // A golden folder outside the suite's.
    let s = suite(
        &here,
        &format!(
            "golden = \"../victim\"\n[[case]]\nscenario = {scenario:?}\nset = [\"duration=0.05\"]\n"
        ),
    );
    refused(
        &terrasim(&here, &["regress", s.to_str().unwrap(), "--bless"]),
        &["golden"],
    );
    victim.untouched();
    // A scenario whose own name is a path.
    let bad = here.join("bad.toml");
    let text = std::fs::read_to_string(common::repo("scenarios/straight_dry.toml"))
        .unwrap()
        .replacen(
            "name = \"straight_dry\"",
            "name = \"../victim/victimdir\"",
            1,
        );
    assert!(text.contains("../victim/victimdir"));
    let text = text.replace("\"../", &format!("\"{}/", common::repo("").display()));
    std::fs::write(&bad, text).unwrap();
    let s = suite(&here, "golden = \"golden\"\nscenarios = [\"bad.toml\"]\n");
    refused(
        &terrasim(&here, &["regress", s.to_str().unwrap(), "--bless"]),
        &["name"],
    );
    victim.untouched();
    // A golden folder that is a link out of the suite's folder.
    std::os::unix::fs::symlink(&victim.0, here.join("golden")).unwrap();
    let s = suite(
        &here,
        &format!(
            "golden = \"golden\"\n[[case]]\nscenario = {scenario:?}\nname = \"ok\"\nset = [\"duration=0.05\"]\n"
        ),
    );
    let e = refused(
        &terrasim(&here, &["regress", s.to_str().unwrap(), "--bless"]),
        &["symbolic link"],
    );
    assert!(e.contains("golden"), "{e}");
    victim.untouched();
    // Nothing left behind in the temporary folder.
    let left: Vec<_> = std::fs::read_dir(here.join("tmp")).unwrap().collect();
    assert!(left.is_empty(), "scratch left behind: {left:?}");
}

// ---------------------------------------------------------------- rerun

/// A recording's `terrasim` metadata and its attachments (name, bytes).
type Recording = (BTreeMap<String, String>, Vec<(String, Vec<u8>)>);

/// A real recording's metadata and attachments (recorded once).
fn recording() -> &'static Recording {
    static REC: std::sync::OnceLock<Recording> = std::sync::OnceLock::new();
    REC.get_or_init(|| {
        let s = terrasim::scenario::Scenario::load_with(
            &common::repo("scenarios/straight_dry.toml"),
            &[terrasim::scenario::Override::parse("duration=0.1").unwrap()],
        )
        .unwrap();
        let bytes = common::recorded_mcap(&s, &sandbox("recording"));
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let i = summary
            .metadata_indexes
            .iter()
            .find(|m| m.name == "terrasim")
            .unwrap();
        let meta = mcap::read::metadata(&bytes, i).unwrap().metadata;
        let files = summary
            .attachment_indexes
            .iter()
            .map(|a| {
                (
                    a.name.clone(),
                    mcap::read::attachment(&bytes, a).unwrap().data.into_owned(),
                )
            })
            .collect();
        (meta, files)
    })
}

/// An MCAP holding `meta` as the `terrasim` record and `files` as attachments.
fn mcap_of(meta: &BTreeMap<String, String>, files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        w.write_metadata(&mcap::records::Metadata {
            name: "terrasim".into(),
            metadata: meta.clone(),
        })
        .unwrap();
        for (name, data) in files {
            w.attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: name.clone(),
                media_type: "application/octet-stream".into(),
                data: std::borrow::Cow::Borrowed(data),
            })
            .unwrap();
        }
        w.finish().unwrap();
    }
    buf.into_inner()
}

/// Rerun `bytes` as `run --from` would, in folder `dir` (its tmp/ the
/// temporary folder); returns the output.
fn rerun(dir: &Path, bytes: &[u8], out: Option<&str>) -> Output {
    std::fs::create_dir_all(dir.join("tmp")).unwrap();
    std::fs::write(dir.join("given.mcap"), bytes).unwrap();
    let mut args = vec!["run", "--from", "given.mcap", "--no-plots"];
    if let Some(o) = out {
        args.extend(["--out", o]);
    }
    let o = terrasim(dir, &args);
    let left: Vec<_> = std::fs::read_dir(dir.join("tmp")).unwrap().collect();
    assert!(
        left.is_empty(),
        "the rerun left its scratch behind: {left:?}"
    );
    o
}

#[test]
fn a_recording_cannot_write_outside_its_rerun() {
    let root = sandbox("rerun");
    let victim = Victim::new(&root);
    let here = root.join("work");
    let (meta, files) = recording();
    let victim_file = victim.0.join("file.txt").to_string_lossy().into_owned();
    // scenario_file: absolute, climbing, a path.
    for bad in [
        victim_file.as_str(),
        "../../victim/file.txt",
        "sub/x.toml",
        "..",
    ] {
        let mut m = meta.clone();
        m.insert("scenario_file".into(), bad.into());
        refused(
            &rerun(&here, &mcap_of(&m, files), Some("o")),
            &["scenario_file"],
        );
        victim.untouched();
    }
    // Attachment names: absolute, escapes, NUL.
    for bad in [victim_file.as_str(), "a/\u{0}b", "x/\u{7}.urdf"] {
        let mut f = files.clone();
        f.push((bad.into(), b"owned".to_vec()));
        refused(
            &rerun(&here, &mcap_of(meta, &f), Some("o")),
            &["attachment name"],
        );
        victim.untouched();
    }
    // A name that climbs far stays inside the scratch folder: accepted as a
    // file, but the scenario does not read it, so no harm; the rerun runs.
    let mut f = files.clone();
    f.push((
        "../../../../../../victim/file.txt".into(),
        b"owned".to_vec(),
    ));
    let o = rerun(&here, &mcap_of(meta, &f), Some("o"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    victim.untouched();
    // The scenario's own name as the default output folder.
    let mut f = files.clone();
    let toml = f.iter_mut().find(|(n, _)| n == "scenario.toml").unwrap();
    let text = String::from_utf8(toml.1.clone()).unwrap();
    toml.1 = text
        .replacen(
            "name = \"straight_dry\"",
            &format!("name = {:?}", victim.0.join("victimdir").display()),
            1,
        )
        .into_bytes();
    refused(&rerun(&here, &mcap_of(meta, &f), None), &["name"]);
    victim.untouched();
    // Two scenario attachments, or one input twice.
    let mut f = files.clone();
    f.push(("scenario.toml".into(), b"name = \"other\"".to_vec()));
    refused(
        &rerun(&here, &mcap_of(meta, &f), Some("o")),
        &["two `scenario.toml`"],
    );
    let mut f = files.clone();
    let urdf = f
        .iter()
        .find(|(n, _)| n.ends_with("robot.urdf"))
        .unwrap()
        .clone();
    f.push(urdf);
    refused(
        &rerun(&here, &mcap_of(meta, &f), Some("o")),
        &["two attachments"],
    );
    victim.untouched();
}

#[test]
fn a_rerun_reads_only_what_the_recording_holds() {
    let root = sandbox("rerun_reads");
    let here = root.join("work");
    let (meta, files) = recording();
    // Only the scenario attached: its ../robot.urdf is not in the recording.
    // A planted robot.urdf beside the temporary folder must not be read.
    std::fs::create_dir_all(here.join("tmp")).unwrap();
    std::fs::write(here.join("robot.urdf"), b"<robot name=\"planted\"/>").unwrap();
    let only: Vec<_> = files
        .iter()
        .filter(|(n, _)| n == "scenario.toml")
        .cloned()
        .collect();
    refused(
        &rerun(&here, &mcap_of(meta, &only), Some("o")),
        &["does not hold", "robot.urdf"],
    );
    // A scenario naming an absolute path of the host.
    let mut f = files.clone();
    let toml = f.iter_mut().find(|(n, _)| n == "scenario.toml").unwrap();
    let host = common::repo("robot.urdf");
    let text = String::from_utf8(toml.1.clone()).unwrap().replace(
        "urdf = \"../robot.urdf\"",
        &format!("urdf = {:?}", host.display()),
    );
    assert!(text.contains(host.to_str().unwrap()));
    toml.1 = text.into_bytes();
    refused(
        &rerun(&here, &mcap_of(meta, &f), Some("o")),
        &["does not hold"],
    );
    // The untouched recording reruns.
    let o = rerun(&here, &mcap_of(meta, files), Some("o"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn recordings_that_are_not_sound_are_refused_not_panicked_on() {
    let here = sandbox("rerun_unsound");
    let (meta, files) = recording();
    let good = mcap_of(meta, files);
    // A corrupt start magic.
    let mut bad = good.clone();
    bad[1] = b'X';
    refused(&rerun(&here, &bad, Some("o")), &["magic"]);
    // A metadata index whose offset + length overflows (mcap 0.26 panics on
    // it); the footer's summary CRC cleared so the reader gets that far.
    let mut bad = good.clone();
    let name = b"\x08\x00\x00\x00terrasim";
    let at = (0..bad.len() - name.len())
        .rev()
        .find(|&i| &bad[i..i + name.len()] == name && i >= 25 && bad[i - 25] == 0x0d)
        .expect("the metadata index record");
    bad[at - 16..at - 8].copy_from_slice(&(u64::MAX - 15).to_le_bytes());
    bad[at - 8..at].copy_from_slice(&32u64.to_le_bytes());
    let crc = bad.len() - 8 - 4;
    bad[crc..crc + 4].copy_from_slice(&[0; 4]);
    refused(&rerun(&here, &bad, Some("o")), &["past the end"]);
    // The same file given to diff: no panic either.
    std::fs::write(here.join("bad.mcap"), &bad).unwrap();
    std::fs::write(here.join("good.mcap"), &good).unwrap();
    let o = terrasim(&here, &["diff", "good.mcap", "bad.mcap"]);
    assert_ne!(
        o.status.code(),
        Some(101),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Random names: climbing, absolute, NUL, control characters, unicode.
fn random_name(rng: &mut impl Rng) -> String {
    const PARTS: &[&str] = &[
        "..",
        ".",
        "",
        "/",
        "a",
        "robot.urdf",
        "terrain",
        "\u{0}",
        "\u{1b}[31m",
        "\n",
        "ü",
        "名前",
        "\u{202e}",
        "scenario.toml",
        "x y",
        "...",
        "\\",
        "~",
    ];
    let n = rng.random_range(1..6);
    (0..n)
        .map(|_| PARTS[rng.random_range(0..PARTS.len())])
        .collect::<Vec<_>>()
        .join(if rng.random_bool(0.7) { "/" } else { "" })
}

#[test]
fn random_recordings_never_panic_and_never_write_outside_the_scratch_folder() {
    let root = sandbox("rerun_random");
    let (meta, files) = recording();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(30);
    for case in 0..300 {
        let mut m = meta.clone();
        let mut f = files.clone();
        for _ in 0..rng.random_range(0..4) {
            match rng.random_range(0..6) {
                0 => {
                    m.insert("scenario_file".into(), random_name(&mut rng));
                }
                1 => {
                    let k = [
                        "seed",
                        "overrides",
                        "attachments",
                        "not_attached",
                        "scenario_file",
                    ][rng.random_range(0..5)];
                    let v = [
                        random_name(&mut rng),
                        "[\"a=\"]".into(),
                        "nan".into(),
                        "".into(),
                    ][rng.random_range(0..4)]
                    .clone();
                    m.insert(k.into(), v);
                }
                2 => f.push((
                    random_name(&mut rng),
                    vec![rng.random(); rng.random_range(0..64)],
                )),
                3 => {
                    if !f.is_empty() {
                        let i = rng.random_range(0..f.len());
                        f[i].0 = random_name(&mut rng);
                    }
                }
                4 => {
                    if !f.is_empty() {
                        let i = rng.random_range(0..f.len());
                        f.remove(i);
                    }
                }
                _ => {
                    m.remove("seed");
                }
            }
        }
        let bytes = mcap_of(&m, &f);
        let file = root.join("case.mcap");
        std::fs::write(&file, &bytes).unwrap();
        let scratch = root.join("scratch");
        let _ = std::fs::remove_dir_all(&scratch);
        std::fs::create_dir_all(&scratch).unwrap();
        let got = std::panic::catch_unwind(|| provenance::scenario_from(&file, &scratch));
        assert!(got.is_ok(), "case {case} panicked: {m:?}");
        // Only the case file, and the scratch folder with what it wrote.
        let mut names: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["case.mcap", "scratch"],
            "case {case} wrote outside: {m:?}"
        );
    }
}

// ---------------------------------------------------------------- studies

#[test]
fn a_study_folder_cannot_send_its_results_out_through_a_link() {
    let root = sandbox("study_link");
    let victim = Victim::new(&root);
    let here = root.join("work");
    std::fs::create_dir_all(here.join("tmp")).unwrap();
    common::study_file(&here, "links", "replicates = 2\n");
    let o = terrasim(&here, &["plan", "study.toml", "--out", "s"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // A shared study folder whose run folder is a link to the victim.
    std::fs::create_dir_all(here.join("s/runs")).unwrap();
    std::os::unix::fs::symlink(victim.0.join("victimdir"), here.join("s/runs/000001")).unwrap();
    let o = terrasim(&here, &["run", "s/manifest.json"]);
    refused(&o, &["000001", "symbolic link"]);
    victim.untouched();
    // A study whose name is a path.
    common::study_file(&here, "../../victim/victimdir", "replicates = 2\n");
    refused(
        &terrasim(&here, &["plan", "study.toml"]),
        &["study.toml", "name"],
    );
    victim.untouched();
}

#[test]
fn init_never_writes_through_a_link() {
    let root = sandbox("init_link");
    let victim = Victim::new(&root);
    let dir = root.join("into");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::create_dir_all(root.join("tmp")).unwrap();
    // A dangling link where robot.urdf goes: refused, its target not made.
    std::os::unix::fs::symlink(victim.0.join("made_by_init.urdf"), dir.join("robot.urdf")).unwrap();
    refused(&terrasim(&root, &["init", "into"]), &["robot.urdf"]);
    refused(
        &terrasim(&root, &["init", "into", "--force"]),
        &["robot.urdf", "symbolic link"],
    );
    victim.untouched();
}

// ---------------------------------------------------------------- the policy

#[test]
fn random_names_through_the_path_policy_always_land_inside_the_folder() {
    use terrasim::contain::{Within, component};
    let root = sandbox("policy");
    let victim = Victim::new(&root);
    let inside = root.join("inside");
    let w = Within::new(&inside).unwrap();
    // Links planted inside, pointing out: a folder and a dangling file.
    std::os::unix::fs::symlink(&victim.0, inside.join("out")).unwrap();
    std::os::unix::fs::symlink(victim.0.join("new.txt"), inside.join("dangling")).unwrap();
    let canon = std::fs::canonicalize(&inside).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
    let mut written = 0;
    for case in 0..3000 {
        let mut name = random_name(&mut rng);
        if rng.random_bool(0.2) {
            name = format!(
                "{}/{name}",
                ["out", "dangling", "ok"][rng.random_range(0..3)]
            );
        }
        let ok_component = component(&name).is_ok();
        match w.write(Path::new(&name), b"x") {
            Ok(p) => {
                written += 1;
                let real = std::fs::canonicalize(&p).unwrap();
                assert!(
                    real.starts_with(&canon),
                    "case {case}: {name:?} landed at {real:?}"
                );
                if ok_component {
                    assert_eq!(p, inside.join(&name), "case {case}");
                }
            }
            Err(e) => {
                let shown = e.to_string();
                assert!(
                    !shown.chars().any(|c| c.is_control() && c != '\n'),
                    "case {case}: a control character in the error {shown:?}"
                );
            }
        }
    }
    assert!(
        written > 100,
        "too few names accepted to prove anything: {written}"
    );
    victim.untouched();
}

#[test]
fn gain_writes_only_inside_the_scenario_s_folder() {
    let root = sandbox("gain");
    let victim = Victim::new(&root);
    let here = root.join("work");
    std::fs::create_dir_all(here.join("tmp")).unwrap();
    let text = std::fs::read_to_string(common::repo("scenarios/fig6_longitudinal.toml"))
        .unwrap()
        .replace("\"../", &format!("\"{}/", common::repo("").display()));
    for bad in ["../victim/file.txt", "/tmp/x.json"] {
        let victim_text = text.replacen(
            "gain = \"gains/fig6_longitudinal.json\"",
            &format!("gain = {bad:?}"),
            1,
        );
        assert!(victim_text.contains(bad));
        std::fs::write(here.join("s.toml"), victim_text).unwrap();
        refused(
            &terrasim(&here, &["gain", "s.toml"]),
            &["s.toml", "estimator.gain"],
        );
        victim.untouched();
    }
}
