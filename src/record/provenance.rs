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

/// The metadata and attachments describing a run of `s` (seed `s.seed`).
pub fn describe(s: &Scenario) -> std::io::Result<(BTreeMap<String, String>, Vec<Input>)> {
    // A scenario built in code (the benchmarks) has no file to attach.
    let mut inputs: Vec<Input> = std::fs::read(&s.file)
        .ok()
        .map(|data| Input {
            name: SCENARIO_ATTACHMENT.into(),
            media_type: "application/toml",
            data,
        })
        .into_iter()
        .collect();
    let mut skipped = Vec::new();
    for p in s.inputs() {
        let full = s.resolve(&p);
        let name = p.to_string_lossy().into_owned();
        if std::fs::metadata(&full)?.len() > ATTACH_LIMIT {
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
            data: std::fs::read(&full)?,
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
        ("seed".into(), s.seed.to_string()),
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

/// How many `..` a relative path climbs above its start at most, or None
/// for a path that is absolute or otherwise not plain.
fn climb(p: &Path) -> Option<usize> {
    let (mut depth, mut most) = (0i64, 0i64);
    for c in p.components() {
        match c {
            Component::ParentDir => {
                depth -= 1;
                most = most.min(depth);
            }
            Component::Normal(_) => depth += 1,
            Component::CurDir => {}
            _ => return None,
        }
    }
    Some((-most) as usize)
}

/// Rebuild the scenario a recording at `mcap` was made from in folder
/// `scratch` (its inputs written under the names the scenario uses) and
/// read it with the recorded overrides and seed.
pub fn scenario_from(mcap: &Path, scratch: &Path) -> Result<Scenario, RerunError> {
    let err = |reason: String| RerunError {
        file: mcap.to_path_buf(),
        reason,
    };
    let bytes = crate::input::read_bytes(mcap, "MCAP recording", crate::budget::limit())
        .map_err(|e| err(e.to_string()))?;
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| err(format!("unreadable MCAP ({e})")))?
        .ok_or_else(|| {
            err(
                "it has no summary section (a recording cut short: rerun its scenario instead)"
                    .into(),
            )
        })?;
    let meta_index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == METADATA)
        .ok_or_else(|| {
            err(format!(
                "no `{METADATA}` metadata record (not written by terrasim, or by an older one)"
            ))
        })?;
    let meta = mcap::read::metadata(&bytes, meta_index)
        .map_err(|e| err(format!("unreadable metadata ({e})")))?
        .metadata;
    let get = |k: &str| {
        meta.get(k)
            .ok_or_else(|| err(format!("metadata has no `{k}`")))
    };
    let list = |k: &str| -> Result<Vec<String>, RerunError> {
        serde_json::from_str(get(k)?).map_err(|e| err(format!("metadata `{k}`: {e}")))
    };
    let skipped = list("not_attached")?;
    if !skipped.is_empty() {
        return Err(err(format!(
            "inputs too large to attach: {}",
            skipped.join(", ")
        )));
    }
    let seed: u64 = get("seed")?
        .parse()
        .map_err(|e| err(format!("metadata `seed`: {e}")))?;
    let mut files = BTreeMap::new();
    for a in &summary.attachment_indexes {
        let at = mcap::read::attachment(&bytes, a)
            .map_err(|e| err(format!("attachment `{}`: {e}", a.name)))?;
        files.insert(a.name.clone(), at.data.into_owned());
    }
    let scenario_text = files
        .remove(SCENARIO_ATTACHMENT)
        .ok_or_else(|| {
            err(format!(
                "no `{SCENARIO_ATTACHMENT}` attachment (its scenario was built in code, not read from a file)"
            ))
        })?;
    // Place the scenario deep enough that every `..` of its inputs stays
    // inside the scratch folder.
    let mut deepest = 0;
    for name in files.keys() {
        deepest = deepest.max(
            climb(Path::new(name))
                .ok_or_else(|| err(format!("attachment name `{name}` is not a relative path")))?,
        );
    }
    let mut dir = scratch.to_path_buf();
    for k in 0..deepest {
        dir.push(format!("d{k}"));
    }
    let io = |p: &Path, e: std::io::Error| err(format!("{}: {e}", p.display()));
    for (name, data) in &files {
        let p = dir.join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).map_err(|e| io(parent, e))?;
        }
        std::fs::write(&p, data).map_err(|e| io(&p, e))?;
    }
    std::fs::create_dir_all(&dir).map_err(|e| io(&dir, e))?;
    let file_name = get("scenario_file")?;
    let path = dir.join(if file_name.is_empty() {
        "scenario.toml"
    } else {
        file_name
    });
    std::fs::write(&path, &scenario_text).map_err(|e| io(&path, e))?;
    let overrides = list("overrides")?
        .iter()
        .map(|o| Override::parse(o).map_err(|e| err(e.to_string())))
        .collect::<Result<Vec<_>, _>>()?;
    let mut s = Scenario::load_with(&path, &overrides).map_err(|e| err(e.to_string()))?;
    s.seed = seed;
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn climbs_count_the_deepest_parent() {
        assert_eq!(climb(Path::new("../robot.urdf")), Some(1));
        assert_eq!(climb(Path::new("a/../../b/../../c")), Some(2));
        assert_eq!(climb(Path::new("x.toml")), Some(0));
        assert_eq!(climb(Path::new("/etc/passwd")), None);
    }
}
