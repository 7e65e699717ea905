//! `--set PATH=VALUE`: changes to a scenario's TOML before it is read, so an
//! overridden scenario is checked exactly like a file that says the same.
//! PATH is a dotted key path with array indices (`formation.slip_pid.kp`,
//! `robot[1].urdf`, `robot[*].drive.cap` for every robot, `terrain.amplitude`,
//! `surface.default`); VALUE is a TOML value (`1.5`, `"../robot_2wd.urdf"`,
//! `[0.5, 0.5]`, `{ kp = 1.0, ki = 0.0, kd = 0.1 }`), or, when it does not
//! parse as one, a bare string (`surface.default=robot_wet`). Paths inside
//! values are relative to the scenario file, as in the file itself.

use std::fmt;

/// One step of an override's path.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Step {
    /// A table key.
    Key(String),
    /// One element of an array.
    Index(usize),
    /// Every element of an array (`[*]`).
    All,
}

/// One `PATH=VALUE` override.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The path as written (`robot[1].urdf`).
    pub path: String,
    /// The value.
    pub value: toml::Value,
    steps: Vec<Step>,
}

/// An override that cannot be understood or applied.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("--set {}: {reason}", crate::echo::shown(.text))]
pub struct OverrideError {
    /// The override as given.
    pub text: String,
    /// What is wrong, and what was expected.
    pub reason: String,
}

/// The most steps an override's path may have: far more than any
/// scenario's nesting, and a bound on the recursion that applies it.
pub(super) const MAX_STEPS: usize = 32;

fn parse_path(full: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    if full.is_empty() {
        return Err("empty path: expected a key path such as `formation.slip_pid.kp`".into());
    }
    let path = &crate::echo::shown(full);
    for raw in full.split('.') {
        let part = &crate::echo::shown(raw);
        let (key, mut rest) = match raw.find('[') {
            Some(i) => (&raw[..i], &raw[i..]),
            None => (raw, ""),
        };
        if steps.len() >= MAX_STEPS {
            return Err(format!(
                "`{path}`: expected a path of at most {MAX_STEPS} steps (keys and indices)"
            ));
        }
        let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if key.is_empty() || !key.chars().all(bare) {
            return Err(format!(
                "`{part}` in `{path}`: expected a key (letters, digits, `_`, `-`) with optional [N] or [*]"
            ));
        }
        steps.push(Step::Key(key.to_string()));
        while !rest.is_empty() {
            let close = rest
                .find(']')
                .filter(|_| rest.starts_with('['))
                .ok_or_else(|| {
                    format!(
                        "`{part}` in `{path}`: expected [N] or [*] after `{}`",
                        crate::echo::shown(key)
                    )
                })?;
            if steps.len() >= MAX_STEPS {
                return Err(format!(
                    "`{path}`: expected a path of at most {MAX_STEPS} steps (keys and indices)"
                ));
            }
            let inner = &rest[1..close];
            steps.push(if inner == "*" {
                Step::All
            } else {
                Step::Index(inner.parse().map_err(|_| {
                    format!(
                        "`[{}]` in `{path}`: expected an index (0, 1, ...) or *",
                        crate::echo::shown(inner)
                    )
                })?)
            });
            rest = &rest[close + 1..];
        }
    }
    Ok(steps)
}

impl Override {
    /// Parse `PATH=VALUE`.
    pub fn parse(text: &str) -> Result<Self, OverrideError> {
        let err = |reason: String| OverrideError {
            text: text.to_string(),
            reason,
        };
        let (path, value) = text
            .split_once('=')
            .ok_or_else(|| err("expected PATH=VALUE, e.g. formation.slip_pid.kp=0.5".into()))?;
        let path = path.trim();
        let steps = parse_path(path).map_err(err)?;
        let value = value.trim();
        if value.is_empty() {
            return Err(err("empty value: expected a TOML value".into()));
        }
        let value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").expect("the key just written"),
            Err(_) => toml::Value::String(value.to_string()),
        };
        Ok(Self {
            path: path.to_string(),
            value,
            steps,
        })
    }

    /// Apply to a scenario's TOML table. Missing tables on the way are
    /// created (the scenario's own check then says what they lack);
    /// indices must exist.
    pub fn apply(&self, table: &mut toml::Table) -> Result<(), OverrideError> {
        let mut here = Place::Table(table);
        self.walk(&mut here, 0, "").map_err(|reason| OverrideError {
            text: self.to_string(),
            reason,
        })
    }

    fn walk(&self, here: &mut Place<'_>, i: usize, at: &str) -> Result<(), String> {
        let last = i + 1 == self.steps.len();
        match (&self.steps[i], here) {
            (Step::Key(k), Place::Table(t)) => {
                let at = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                if last {
                    t.insert(k.clone(), self.value.clone());
                    return Ok(());
                }
                let next = t
                    .entry(k.clone())
                    .or_insert_with(|| match self.steps[i + 1] {
                        Step::Key(_) => toml::Value::Table(toml::Table::new()),
                        _ => toml::Value::Array(Vec::new()),
                    });
                self.walk(&mut Place::of(next, &at)?, i + 1, &at)
            }
            (Step::Index(n), Place::Array(a)) => {
                let len = a.len();
                let el = a.get_mut(*n).ok_or_else(|| {
                    if len == 0 {
                        format!("`{at}` has no entries: [{n}] does not exist")
                    } else {
                        format!(
                            "`{at}` has {len} entries: expected an index 0..={}",
                            len - 1
                        )
                    }
                })?;
                let at = format!("{at}[{n}]");
                if last {
                    *el = self.value.clone();
                    return Ok(());
                }
                self.walk(&mut Place::of(el, &at)?, i + 1, &at)
            }
            (Step::All, Place::Array(a)) => {
                if a.is_empty() {
                    return Err(format!("`{at}` has no entries for [*] to change"));
                }
                for (n, el) in a.iter_mut().enumerate() {
                    let at = format!("{at}[{n}]");
                    if last {
                        *el = self.value.clone();
                    } else {
                        self.walk(&mut Place::of(el, &at)?, i + 1, &at)?;
                    }
                }
                Ok(())
            }
            (Step::Key(k), Place::Array(_)) => Err(format!(
                "`{at}` is an array: expected [N] or [*] before `.{k}`"
            )),
            (_, Place::Table(_)) => Err(format!("`{at}` is a table, not an array: no index")),
        }
    }
}

/// Where a path step lands: a table or an array.
enum Place<'a> {
    Table(&'a mut toml::Table),
    Array(&'a mut Vec<toml::Value>),
}

impl<'a> Place<'a> {
    fn of(v: &'a mut toml::Value, at: &str) -> Result<Self, String> {
        match v {
            toml::Value::Table(t) => Ok(Self::Table(t)),
            toml::Value::Array(a) => Ok(Self::Array(a)),
            other => Err(format!(
                "`{at}` is a {}, not a table or an array: nothing below it to set",
                other.type_str()
            )),
        }
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.path, self.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn keys_indices_and_every_element_are_set() {
        let mut t = table("a = 1\n[[robot]]\nurdf = \"x\"\n[[robot]]\nurdf = \"y\"\n");
        Override::parse("robot[1].urdf=\"z\"")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["robot"][1]["urdf"].as_str(), Some("z"));
        assert_eq!(t["robot"][0]["urdf"].as_str(), Some("x"));
        Override::parse("robot[*].cap = 0.5")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["robot"][0]["cap"].as_float(), Some(0.5));
        assert_eq!(t["robot"][1]["cap"].as_float(), Some(0.5));
        Override::parse("formation.slip_pid.kp=2")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["formation"]["slip_pid"]["kp"].as_integer(), Some(2));
        Override::parse("surface.default=robot_wet")
            .unwrap()
            .apply(&mut t)
            .unwrap();
        assert_eq!(t["surface"]["default"].as_str(), Some("robot_wet"));
        let o = Override::parse("size=[1.0, 2.0]").unwrap();
        assert_eq!(o.to_string(), "size=[1.0, 2.0]");
    }

    #[test]
    fn bad_paths_say_what_was_expected() {
        let mut t = table("a = 1\n[[robot]]\nurdf = \"x\"\n");
        let e = |s: &str, t: &mut toml::Table| {
            Override::parse(s)
                .and_then(|o| o.apply(t))
                .unwrap_err()
                .to_string()
        };
        assert!(
            e("robot[3].urdf=1", &mut t).contains("`robot` has 1 entries: expected an index 0..=0")
        );
        assert!(e("a.b=1", &mut t).contains("`a` is a integer, not a table"));
        assert!(e("robot.urdf=1", &mut t).contains("`robot` is an array: expected [N]"));
        assert!(e("a[0]=1", &mut t).contains("`a` is a integer"));
        assert!(e("noequals", &mut t).contains("expected PATH=VALUE"));
        assert!(e("x=", &mut t).contains("empty value"));
        assert!(e("=1", &mut t).contains("empty path"));
        assert!(e("robot[x].urdf=1", &mut t).contains("expected an index"));
        assert!(e("robot[0.urdf=1", &mut t).contains("expected [N] or [*]"));
        assert!(e("a b=1", &mut t).contains("expected a key"));
    }
}
