//! `terrasim diff A B`: two recordings compared channel by channel and
//! field by field (the JSON channels: body state, wheels, estimates; and
//! every frame of `/tf`; other channels byte for byte), with
//! the largest absolute and relative difference and the first time a
//! tolerance is passed, plus what differs in their attached inputs and
//! metadata. Messages are paired by their order within each channel.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::echo::shown;
use crate::record::mcap_read;

/// Tolerances: a value pair passes when |a - b| <= abs or
/// |a - b| <= rel max(|a|, |b|).
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    /// Default absolute tolerance.
    #[serde(default = "default_abs")]
    pub abs: f64,
    /// Default relative tolerance.
    #[serde(default = "default_rel")]
    pub rel: f64,
    /// Per channel and field (first match wins).
    #[serde(default)]
    pub rule: Vec<Rule>,
}

/// A tolerance for the fields matching a pattern.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Rule {
    /// `CHANNEL:FIELD` with `*` matching any run of characters
    /// (`/*/wheel/*:slip`, `/r0/state:position*`).
    #[serde(rename = "match")]
    pub pattern: String,
    /// Absolute tolerance.
    pub abs: f64,
    /// Relative tolerance.
    pub rel: f64,
}

fn default_abs() -> f64 {
    1e-9
}

/// One part in 10^6: the recordings hold f64 values, so this is a choice of
/// what counts as the same run (a rerun on another machine, another
/// thread count), not a limit of the numbers.
fn default_rel() -> f64 {
    1e-6
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            abs: default_abs(),
            rel: default_rel(),
            rule: vec![],
        }
    }
}

/// `*`-glob match (`*`: any run of characters), in time linear in the
/// pattern times the text: one backtrack point, the last `*`, suffices for a
/// pattern whose only wildcard is `*`, so no pattern backtracks without end.
fn glob(pattern: &str, s: &str) -> bool {
    let (p, t): (Vec<char>, Vec<char>) = (pattern.chars().collect(), s.chars().collect());
    let (mut pi, mut ti) = (0, 0);
    // The last star seen, and where in the text its run now ends.
    let mut star: Option<(usize, usize)> = None;
    while ti < t.len() {
        if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ti));
            pi += 1;
        } else if pi < p.len() && p[pi] == t[ti] {
            pi += 1;
            ti += 1;
        } else if let Some((sp, st)) = star {
            // Let the star take one more character and try again after it.
            star = Some((sp, st + 1));
            pi = sp + 1;
            ti = st + 1;
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

impl Tolerances {
    /// Read a tolerance file.
    pub fn load(path: &Path) -> Result<Self, DiffError> {
        let fail = |reason: String| DiffError {
            file: path.to_path_buf(),
            reason,
        };
        let t: Self =
            crate::input::read_toml(path, "diff tolerances").map_err(|e| fail(e.reason()))?;
        // A NaN or negative tolerance passes or fails everything silently.
        let c = crate::input::Check::new(path);
        let check = |field: String, v: f64| {
            c.non_negative(&field, v, "tolerance")
                .map_err(|e| fail(format!("field `{}`: expected {}", e.field, e.expected)))
        };
        check("abs".into(), t.abs)?;
        check("rel".into(), t.rel)?;
        for (k, r) in t.rule.iter().enumerate() {
            check(format!("rule[{k}].abs"), r.abs)?;
            check(format!("rule[{k}].rel"), r.rel)?;
        }
        Ok(t)
    }

    /// (abs, rel) for a channel's field.
    pub fn of(&self, key: &str) -> (f64, f64) {
        self.rule
            .iter()
            .find(|r| glob(&r.pattern, key))
            .map_or((self.abs, self.rel), |r| (r.abs, r.rel))
    }
}

/// One field's comparison.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldDiff {
    /// `CHANNEL:FIELD`.
    pub key: String,
    /// Values compared.
    pub samples: usize,
    /// Largest |a - b|.
    pub max_abs: f64,
    /// Largest |a - b| / max(|a|, |b|).
    pub max_rel: f64,
    /// Simulation time at which the tolerance was first passed, s.
    pub first_exceeded_s: Option<f64>,
}

/// A whole comparison.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Diff {
    /// Per field, in key order.
    pub fields: Vec<FieldDiff>,
    /// Structural differences: channels in one file only, message counts,
    /// non-JSON channels whose bytes differ, unpaired fields.
    pub structure: Vec<String>,
    /// Differences of the attached inputs and the metadata.
    pub inputs: Vec<String>,
}

impl Diff {
    /// Whether the recordings agree within the tolerances (inputs may
    /// differ: that is reported, not judged).
    pub fn within(&self) -> bool {
        self.structure.is_empty() && self.fields.iter().all(|f| f.first_exceeded_s.is_none())
    }

    /// A plain-text report: the fields that passed their tolerance first,
    /// then the largest differences.
    pub fn describe(&self) -> String {
        let mut s = String::new();
        // Topics, field names and values come from the files: shown cut
        // short, their control characters escaped.
        for line in &self.inputs {
            s += &format!("inputs: {}\n", crate::echo::message(line));
        }
        for line in &self.structure {
            s += &format!("structure: {}\n", crate::echo::message(line));
        }
        let mut fields: Vec<&FieldDiff> = self.fields.iter().filter(|f| f.max_abs > 0.0).collect();
        fields.sort_by(|a, b| {
            a.first_exceeded_s
                .unwrap_or(f64::INFINITY)
                .total_cmp(&b.first_exceeded_s.unwrap_or(f64::INFINITY))
                .then(b.max_rel.total_cmp(&a.max_rel))
        });
        let exceeded = self
            .fields
            .iter()
            .filter(|f| f.first_exceeded_s.is_some())
            .count();
        s += &format!(
            "{} fields compared, {} differ, {} beyond tolerance\n",
            self.fields.len(),
            fields.len(),
            exceeded
        );
        if !fields.is_empty() {
            s += &format!(
                "{:<44} {:>8} {:>12} {:>12} {:>12}\n",
                "channel:field", "samples", "max abs", "max rel", "first over s"
            );
        }
        for f in fields.iter().take(40) {
            s += &format!(
                "{:<44} {:>8} {:>12.4e} {:>12.4e} {:>12}\n",
                shown(&f.key),
                f.samples,
                f.max_abs,
                f.max_rel,
                f.first_exceeded_s.map_or("-".into(), |t| format!("{t:.3}"))
            );
        }
        if fields.len() > 40 {
            s += &format!("... and {} more fields that differ\n", fields.len() - 40);
        }
        s += if self.within() {
            "within tolerances\n"
        } else {
            "NOT within tolerances\n"
        };
        s
    }
}

/// A recording that cannot be compared.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {reason}")]
pub struct DiffError {
    /// The file.
    pub file: PathBuf,
    /// Why.
    pub reason: String,
}

/// A run folder's `run.mcap`, or the file itself.
pub fn recording(p: &Path) -> PathBuf {
    if p.is_dir() {
        p.join("run.mcap")
    } else {
        p.to_path_buf()
    }
}

fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Number(n) => {
            out.push((prefix.to_string(), n.as_f64().unwrap_or(f64::NAN)))
        }
        serde_json::Value::Bool(b) => out.push((prefix.to_string(), f64::from(u8::from(*b)))),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}[{i}]"), x, out);
            }
        }
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        _ => {}
    }
}

/// One file's messages of one channel, waiting for their partners.
#[derive(Default)]
struct Queue {
    pending: std::collections::VecDeque<(u64, Vec<u8>)>,
    kind: Kind,
    count: usize,
}

/// How a channel's messages are read into fields.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Kind {
    /// JSON: every number.
    Json,
    /// `foxglove.FrameTransforms` (protobuf): each frame's translation
    /// and rotation, keyed by the child frame.
    Transforms,
    /// Anything else: compared byte for byte.
    #[default]
    Bytes,
}

impl Kind {
    fn of(c: &mcap::Channel) -> Self {
        let schema = c.schema.as_ref().map_or("", |s| s.name.as_str());
        match (c.message_encoding.as_str(), schema) {
            ("json", _) => Self::Json,
            ("protobuf", "foxglove.FrameTransforms") => Self::Transforms,
            _ => Self::Bytes,
        }
    }

    /// A message's fields, in a fixed order (None: unreadable).
    fn fields(self, data: &[u8]) -> Option<Vec<(String, f64)>> {
        let mut out = Vec::new();
        match self {
            Self::Json => flatten("", &serde_json::from_slice(data).ok()?, &mut out),
            Self::Transforms => {
                use foxglove::Decode as _;
                let m = foxglove::messages::FrameTransforms::decode(data).ok()?;
                for t in &m.transforms {
                    let id = &t.child_frame_id;
                    let v = t.translation.unwrap_or_default();
                    let q = t.rotation.unwrap_or_default();
                    for (k, x) in [
                        ("translation.x", v.x),
                        ("translation.y", v.y),
                        ("translation.z", v.z),
                        ("rotation.x", q.x),
                        ("rotation.y", q.y),
                        ("rotation.z", q.z),
                        ("rotation.w", q.w),
                    ] {
                        out.push((format!("{id}.{k}"), x));
                    }
                }
            }
            Self::Bytes => return None,
        }
        Some(out)
    }
}

/// What differs between the attachments and metadata of two files.
fn inputs(a: &[u8], b: &[u8]) -> Vec<String> {
    let read = |bytes: &[u8]| -> (BTreeMap<String, Vec<u8>>, BTreeMap<String, String>) {
        let mut files = BTreeMap::new();
        let mut meta = BTreeMap::new();
        if let Ok(Some(s)) = mcap_read::summary(bytes) {
            for i in &s.attachment_indexes {
                if let Ok(data) = mcap_read::attachment(bytes, i) {
                    files.insert(shown(&i.name), data);
                }
            }
            for i in &s.metadata_indexes {
                if let Ok(m) = mcap_read::metadata(bytes, i) {
                    for (k, v) in m {
                        meta.insert(shown(&format!("{}.{k}", i.name)), v);
                    }
                }
            }
        }
        (files, meta)
    };
    let ((fa, ma), (fb, mb)) = (read(a), read(b));
    let mut out = Vec::new();
    for name in fa.keys().chain(fb.keys().filter(|k| !fa.contains_key(*k))) {
        match (fa.get(name), fb.get(name)) {
            (Some(x), Some(y)) if x != y => out.push(format!("attachment {name} differs")),
            (Some(_), None) => out.push(format!("attachment {name} only in A")),
            (None, Some(_)) => out.push(format!("attachment {name} only in B")),
            _ => {}
        }
    }
    for k in ma.keys().chain(mb.keys().filter(|k| !ma.contains_key(*k))) {
        if ma.get(k) != mb.get(k) {
            let show = |v: Option<&String>| v.map_or("(absent)".to_string(), |s| shown(s));
            out.push(format!(
                "metadata {k}: {} vs {}",
                show(ma.get(k)),
                show(mb.get(k))
            ));
        }
    }
    out
}

/// Compare the recordings at `a` and `b` (files or run folders).
pub fn diff(a: &Path, b: &Path, tol: &Tolerances) -> Result<Diff, DiffError> {
    let (pa, pb) = (recording(a), recording(b));
    let load = |p: &Path| {
        crate::input::read_bytes(p, "MCAP recording", crate::budget::limit()).map_err(|e| {
            DiffError {
                file: p.to_path_buf(),
                reason: e.reason(),
            }
        })
    };
    let (ba, bb) = (load(&pa)?, load(&pb)?);
    fn stream<'a>(bytes: &'a [u8], p: &Path) -> Result<mcap::MessageStream<'a>, DiffError> {
        mcap::MessageStream::new(bytes).map_err(|e| DiffError {
            file: p.to_path_buf(),
            reason: format!("not an MCAP recording ({e})"),
        })
    }
    let mut out = Diff {
        inputs: inputs(&ba, &bb),
        ..Default::default()
    };
    let mut queues: [BTreeMap<String, Queue>; 2] = [BTreeMap::new(), BTreeMap::new()];
    let mut fields: BTreeMap<String, FieldDiff> = BTreeMap::new();
    let mut raw_differs: BTreeMap<String, usize> = BTreeMap::new();
    let mut streams = [stream(&ba, &pa)?, stream(&bb, &pb)?];
    let mut done = [false, false];
    while !(done[0] && done[1]) {
        for side in 0..2 {
            if done[side] {
                continue;
            }
            let topic = match streams[side].next() {
                None => {
                    done[side] = true;
                    continue;
                }
                Some(Err(e)) => {
                    return Err(DiffError {
                        file: [&pa, &pb][side].clone(),
                        reason: format!("unreadable message ({e})"),
                    });
                }
                Some(Ok(m)) => {
                    let q = queues[side].entry(m.channel.topic.clone()).or_default();
                    q.kind = Kind::of(&m.channel);
                    q.count += 1;
                    q.pending.push_back((m.log_time, m.data.into_owned()));
                    m.channel.topic.clone()
                }
            };
            // Pair what both sides now have of this channel.
            let [qa, qb] = &mut queues;
            let (Some(x), Some(y)) = (qa.get_mut(&topic), qb.get_mut(&topic)) else {
                continue;
            };
            while let (Some((t, da)), Some((_, db))) = (x.pending.front(), y.pending.front()) {
                let t_s = *t as f64 * 1e-9;
                if x.kind != Kind::Bytes {
                    compare(
                        &topic,
                        x.kind,
                        t_s,
                        da,
                        db,
                        tol,
                        &mut fields,
                        &mut out.structure,
                    );
                } else if da != db {
                    *raw_differs.entry(topic.clone()).or_default() += 1;
                }
                x.pending.pop_front();
                y.pending.pop_front();
            }
        }
    }
    let [qa, qb] = &queues;
    for (topic, x) in qa {
        match qb.get(topic) {
            None => out.structure.push(format!("channel {topic} only in A")),
            Some(y) if x.count != y.count => out.structure.push(format!(
                "channel {topic}: {} messages in A, {} in B",
                x.count, y.count
            )),
            _ => {}
        }
    }
    for topic in qb.keys().filter(|t| !qa.contains_key(*t)) {
        out.structure.push(format!("channel {topic} only in B"));
    }
    for (topic, n) in raw_differs {
        out.structure.push(format!(
            "channel {topic}: {n} messages differ byte for byte (not compared field by field)"
        ));
    }
    out.fields = fields.into_values().collect();
    Ok(out)
}

/// Add a structural difference once.
fn note(structure: &mut Vec<String>, line: String) {
    if !structure.contains(&line) {
        structure.push(line);
    }
}

#[allow(clippy::too_many_arguments)]
fn compare(
    topic: &str,
    kind: Kind,
    t: f64,
    a: &[u8],
    b: &[u8],
    tol: &Tolerances,
    fields: &mut BTreeMap<String, FieldDiff>,
    structure: &mut Vec<String>,
) {
    let (Some(fa), Some(fb)) = (kind.fields(a), kind.fields(b)) else {
        if a != b {
            note(
                structure,
                format!("channel {topic}: unreadable messages differ"),
            );
        }
        return;
    };
    if fa.len() != fb.len() || fa.iter().zip(&fb).any(|(x, y)| x.0 != y.0) {
        note(
            structure,
            format!("channel {topic}: messages with different fields"),
        );
        return;
    }
    for ((name, x), (_, y)) in fa.iter().zip(&fb) {
        let key = format!("{topic}:{name}");
        let (abs, rel) = tol.of(&key);
        let f = fields.entry(key.clone()).or_insert_with(|| FieldDiff {
            key,
            ..Default::default()
        });
        f.samples += 1;
        let d = (x - y).abs();
        let both_nan = x.is_nan() && y.is_nan();
        let d = if both_nan { 0.0 } else { d };
        let scale = x.abs().max(y.abs());
        let r = if d == 0.0 {
            0.0
        } else {
            d / scale.max(f64::MIN_POSITIVE)
        };
        f.max_abs = f.max_abs.max(if d.is_nan() { f64::INFINITY } else { d });
        f.max_rel = f.max_rel.max(if r.is_nan() { f64::INFINITY } else { r });
        let ok = d <= abs || d <= rel * scale;
        if !ok && f.first_exceeded_s.is_none() {
            f.first_exceeded_s = Some(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn globs_and_rules() {
        assert!(glob("/*/wheel/*:slip", "/r0/wheel/front_left_wheel:slip"));
        assert!(!glob("/*/wheel/*:slip", "/r0/state:speed"));
        assert!(glob("*", ""));
        assert!(glob("a*b*c", "aXbYc"));
        assert!(!glob("a*b*c", "aXbY"));
        let t = Tolerances {
            rule: vec![Rule {
                pattern: "/*/state:position*".into(),
                abs: 0.01,
                rel: 0.0,
            }],
            ..Default::default()
        };
        assert_eq!(t.of("/r0/state:position[0]"), (0.01, 0.0));
        assert_eq!(t.of("/r0/state:speed"), (1e-9, 1e-6));
    }
}
