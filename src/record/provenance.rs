//! What made a recording, inside it: a metadata record `terrasim`
//! (version, scenario name and file name, seed, dt, duration, overrides, the
//! attached inputs) and an attachment per input (the scenario's TOML as
//! read, every URDF, the ground libraries, heightmap, label image and gain
//! file, named as the scenario writes them). From these, `terrasim run
//! --from run.mcap` rebuilds the scenario in a scratch folder and reruns it.

use std::collections::BTreeMap;
use std::path::{Component, Path, PathBuf};

use crate::scenario::{Override, Scenario};

/// Name of the metadata record.
pub const METADATA: &str = "terrasim";
/// Name of the scenario's attachment.
pub const SCENARIO_ATTACHMENT: &str = "scenario.toml";
/// Inputs larger than this are not attached (named in `not_attached`).
pub const ATTACH_LIMIT: u64 = 64 << 20;

/// An input file to attach: its name (as the scenario writes it) and bytes.
pub struct Input {
    /// Name: `scenario.toml`, or the path as written in the scenario.
    pub name: String,
    /// Media type.
    pub media_type: &'static str,
    /// Contents.
    pub data: Vec<u8>,
}

/// The metadata and attachments describing a run of the model compiled
/// from `s`, seeded `seed`.
pub fn describe(
    s: &crate::sim::Source,
    seed: u64,
) -> std::io::Result<(BTreeMap<String, String>, Vec<Input>)> {
    // A scenario built in code (the benchmarks) has no file to attach.
    let mut inputs: Vec<Input> = crate::input::read_bytes(&s.file, "scenario", ATTACH_LIMIT)
        .ok()
        .map(|data| Input {
            name: SCENARIO_ATTACHMENT.into(),
            media_type: "application/toml",
            data,
        })
        .into_iter()
        .collect();
    let mut skipped = Vec::new();
    for (p, full) in &s.inputs {
        let name = p.to_string_lossy().into_owned();
        if std::fs::metadata(full)?.len() > ATTACH_LIMIT {
            skipped.push(name);
            continue;
        }
        let media_type = match p.extension().and_then(|e| e.to_str()) {
            Some("urdf") => "application/xml",
            Some("toml") => "application/toml",
            Some("json") => "application/json",
            Some("csv") => "text/csv",
            Some("png") => "image/png",
            _ => "application/octet-stream",
        };
        inputs.push(Input {
            name,
            media_type,
            data: crate::input::read_bytes(full, "input", ATTACH_LIMIT)
                .map_err(|e| std::io::Error::other(e.to_string()))?,
        });
    }
    let json = |v: &[String]| serde_json::to_string(v).expect("strings are JSON");
    let names: Vec<String> = inputs.iter().map(|i| i.name.clone()).collect();
    let file_name = s
        .file
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let meta = BTreeMap::from([
        ("terrasim_version".into(), env!("CARGO_PKG_VERSION").into()),
        ("scenario".into(), s.name.clone()),
        ("scenario_file".into(), file_name),
        ("seed".into(), seed.to_string()),
        ("dt".into(), s.dt.to_string()),
        ("duration".into(), s.duration.to_string()),
        ("overrides".into(), json(&s.overrides)),
        ("attachments".into(), json(&names)),
        ("not_attached".into(), json(&skipped)),
    ]);
    Ok((meta, inputs))
}

/// A recording that cannot be rerun, and why.
#[derive(Debug, thiserror::Error)]
#[error("{file}: cannot rerun this recording: {reason}")]
pub struct RerunError {
    /// The MCAP.
    pub file: PathBuf,
    /// Why.
    pub reason: String,
}

/// An attachment's name as a path below the scenario's folder: plain
/// components (each a safe name, see [`crate::contain::component`]) and
/// `..`, never absolute. Returns the components, `None` standing for `..`.
fn attachment_path(name: &str) -> Result<Vec<Option<String>>, String> {
    let mut out = Vec::new();
    for c in Path::new(name).components() {
        match c {
            Component::Normal(n) => {
                let n = n.to_str().ok_or("is not UTF-8")?;
                crate::contain::component(n).map_err(|e| e.to_string())?;
                out.push(Some(n.to_string()));
            }
            Component::ParentDir => out.push(None),
            Component::CurDir => {}
            Component::RootDir | Component::Prefix(_) => {
                return Err("is absolute; expected a path relative to the scenario".into());
            }
        }
    }
    if out.last().is_none_or(Option::is_none) {
        return Err("names no file".into());
    }
    Ok(out)
}

/// How many `..` a path climbs above its start at most.
fn climb(parts: &[Option<String>]) -> usize {
    let (mut depth, mut most) = (0i64, 0i64);
    for p in parts {
        depth += if p.is_some() { 1 } else { -1 };
        most = most.min(depth);
    }
    (-most) as usize
}

/// `parts` appended to the folder `base` (both below the scratch folder),
/// `..` taken lexically; `None` if it climbs out of the scratch folder.
fn below(base: &[String], parts: &[Option<String>]) -> Option<PathBuf> {
    let mut at: Vec<&str> = base.iter().map(String::as_str).collect();
    for p in parts {
        match p {
            Some(n) => at.push(n),
            None => {
                at.pop()?;
            }
        }
    }
    Some(at.iter().collect())
}

/// Rebuild the scenario a recording at `mcap` was made from in folder
/// `scratch` (a private folder the caller made and removes: see
/// [`crate::contain::scratch`]), its inputs written under the names the
/// scenario uses, and read it with the recorded overrides and seed.
///
/// Everything in the recording is someone else's word: every attachment
/// name must stay inside `scratch`, each name is attached once, and the
/// scenario may read only files the recording holds, so a rerun never
/// writes outside `scratch` and never reads a file beside it.
pub fn scenario_from(mcap: &Path, scratch: &Path) -> Result<Scenario, RerunError> {
    use super::mcap_read;
    use crate::echo::shown;
    let err = |reason: String| RerunError {
        file: mcap.to_path_buf(),
        reason,
    };
    let bytes = crate::input::read_bytes(mcap, "MCAP recording", crate::budget::limit())
        .map_err(|e| err(e.reason()))?;
    let summary = mcap_read::summary(&bytes).map_err(&err)?.ok_or_else(|| {
        err("it has no summary section (a recording cut short: rerun its scenario instead)".into())
    })?;
    let mut ours = summary
        .metadata_indexes
        .iter()
        .filter(|m| m.name == METADATA);
    let meta_index = ours.next().ok_or_else(|| {
        err(format!(
            "no `{METADATA}` metadata record (not written by terrasim, or by an older one)"
        ))
    })?;
    if ours.next().is_some() {
        return Err(err(format!(
            "two `{METADATA}` metadata records; expected one"
        )));
    }
    let meta = mcap_read::metadata(&bytes, meta_index)
        .map_err(|e| err(format!("metadata `{METADATA}`: {e}")))?;
    let get = |k: &str| {
        meta.get(k)
            .ok_or_else(|| err(format!("metadata has no `{k}`")))
    };
    let list = |k: &str| -> Result<Vec<String>, RerunError> {
        serde_json::from_str(get(k)?).map_err(|e| {
            err(format!(
                "metadata `{k}`: expected a JSON list of strings ({e})"
            ))
        })
    };
    let skipped = list("not_attached")?;
    if !skipped.is_empty() {
        let names: Vec<String> = skipped.iter().map(|n| shown(n)).collect();
        return Err(err(format!(
            "inputs too large to attach: {}",
            shown(&names.join(", "))
        )));
    }
    let seed_text = get("seed")?;
    let seed: u64 = seed_text.parse().map_err(|e| {
        err(format!(
            "metadata `seed`: expected a whole number, got `{}` ({e})",
            shown(seed_text)
        ))
    })?;

    let (files, scenario_text) = attachments(&bytes, &summary, &err)?;
    // Place the scenario deep enough that every `..` of its inputs stays
    // inside the scratch folder.
    let deepest = files.values().map(|(p, _)| climb(p)).max().unwrap_or(0);
    let dir: Vec<String> = (0..deepest).map(|k| format!("d{k}")).collect();
    let within = crate::contain::Within::new(scratch).map_err(|e| err(e.to_string()))?;
    let mut written = std::collections::BTreeSet::new();
    for (parts, data) in files.values() {
        let rel = below(&dir, parts).expect("placed deep enough for every climb");
        if !written.insert(rel.clone()) {
            return Err(err(format!(
                "two attachments name the same file `{}`",
                shown(&rel.to_string_lossy())
            )));
        }
        within.write(&rel, data).map_err(|e| err(e.to_string()))?;
    }
    let file_name = match get("scenario_file")?.as_str() {
        "" => SCENARIO_ATTACHMENT,
        f => crate::contain::component(f)
            .map_err(|e| err(format!("metadata `scenario_file`: {e}")))?,
    };
    let scenario_rel: PathBuf = dir.iter().collect::<PathBuf>().join(file_name);
    if written.contains(&scenario_rel) {
        return Err(err(format!(
            "metadata `scenario_file` `{}` is also the name of an attached input",
            shown(file_name)
        )));
    }
    let path = within
        .write(&scenario_rel, &scenario_text)
        .map_err(|e| err(e.to_string()))?;
    let overrides = list("overrides")?
        .iter()
        .map(|o| Override::parse(o).map_err(|e| err(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let mut s = Scenario::load_with(&path, &overrides).map_err(|e| err(e.to_string()))?;
    only_held(&s, &dir, &written, &err)?;
    s.seed = seed;
    Ok(s)
}

/// The inputs a recording attaches, by name: each as path components below
/// the scenario (checked) and bytes, and the scenario's own text.
fn attachments(
    bytes: &[u8],
    summary: &mcap::Summary,
    err: &dyn Fn(String) -> RerunError,
) -> Result<(InputFiles, Vec<u8>), RerunError> {
    use super::mcap_read;
    use crate::echo::shown;
    let mut files: BTreeMap<String, (Vec<Option<String>>, Vec<u8>)> = BTreeMap::new();
    let mut scenario_text = None;
    for a in &summary.attachment_indexes {
        let name = shown(&a.name);
        let data = mcap_read::attachment(bytes, a)
            .map_err(|e| err(format!("attachment `{name}`: {e}")))?;
        if a.name == SCENARIO_ATTACHMENT {
            if scenario_text.replace(data).is_some() {
                return Err(err(format!(
                    "two `{SCENARIO_ATTACHMENT}` attachments; expected one"
                )));
            }
            continue;
        }
        let parts = attachment_path(&a.name)
            .map_err(|why| err(format!("attachment name `{name}` {why}")))?;
        if files.insert(a.name.clone(), (parts, data)).is_some() {
            return Err(err(format!(
                "two attachments named `{name}`; expected each input once"
            )));
        }
    }
    let scenario_text = scenario_text.ok_or_else(|| {
        err(format!(
            "no `{SCENARIO_ATTACHMENT}` attachment (its scenario was built in code, not read from a file)"
        ))
    })?;
    Ok((files, scenario_text))
}

/// Attached inputs: name -> (path components below the scenario, `None`
/// for `..`; bytes).
type InputFiles = BTreeMap<String, (Vec<Option<String>>, Vec<u8>)>;

/// What scenario `s` reads must be what the recording holds (`written`,
/// below `dir`): never a file beside the scratch folder, never a path of
/// the host's.
fn only_held(
    s: &Scenario,
    dir: &[String],
    written: &std::collections::BTreeSet<PathBuf>,
    err: &dyn Fn(String) -> RerunError,
) -> Result<(), RerunError> {
    use crate::echo::shown;
    for p in s.inputs() {
        let held = p
            .to_str()
            .and_then(|t| attachment_path(t).ok())
            .and_then(|parts| below(dir, &parts));
        if !held.is_some_and(|rel| written.contains(&rel)) {
            return Err(err(format!(
                "its scenario reads `{}`, which the recording does not hold (a rerun reads only the recording's own attachments)",
                shown(&p.to_string_lossy())
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parts(name: &str) -> Vec<Option<String>> {
        attachment_path(name).unwrap()
    }

    #[test]
    fn climbs_count_the_deepest_parent() {
        assert_eq!(climb(&parts("../robot.urdf")), 1);
        assert_eq!(climb(&parts("a/../../b/../../c")), 2);
        assert_eq!(climb(&parts("x.toml")), 0);
        for bad in ["/etc/passwd", "a/\u{1b}x", "..", "a/..", ""] {
            assert!(attachment_path(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn placed_paths_never_leave_the_scratch_folder() {
        let dir = vec!["d0".to_string()];
        assert_eq!(
            below(&dir, &parts("../robot.urdf")),
            Some(PathBuf::from("robot.urdf"))
        );
        assert_eq!(below(&dir, &parts("../../robot.urdf")), None);
        assert_eq!(
            below(&dir, &parts("gains/x.json")),
            Some(PathBuf::from("d0/gains/x.json"))
        );
    }
}
