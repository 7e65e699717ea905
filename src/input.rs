//! Reading input files (scenarios, the surface and soil libraries, terrain
//! sources, URDF extensions): one way to read a TOML file, one error for a
//! value that is not what was expected, and the checks that produce it. Every
//! error names the file, the field (a dotted path such as
//! `robot[1].drive.torque`) and what was expected.

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

/// A value that is not what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: field `{field}`: expected {}", crate::echo::message(.expected))]
pub struct FieldError {
    /// The file that holds the value.
    pub file: PathBuf,
    /// Dotted field path, e.g. `robot[1].drive.torque`.
    pub field: String,
    /// What was expected, and what was found.
    pub expected: String,
}

/// A file that could not be read or parsed.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be read.
    #[error("{file}: cannot read {what}: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What it was meant to be ("scenario", "library").
        what: &'static str,
        /// I/O error.
        source: std::io::Error,
    },
    /// TOML syntax or schema error (the parser's message names key and line).
    #[error("{file}: {}", crate::echo::message(.message))]
    Parse {
        /// The file.
        file: PathBuf,
        /// Parser message.
        message: String,
    },
}

/// The most bytes a text input (scenario, library, URDF, gain file) may
/// hold: far above any real one, far below what would hurt the machine.
pub(crate) const TEXT_LIMIT: u64 = 64 << 20;

impl ReadError {
    /// What went wrong, without the file name (for errors that name the
    /// file their own way).
    pub fn reason(&self) -> String {
        match self {
            Self::Io { source, .. } => source.to_string(),
            Self::Parse { message, .. } => message.clone(),
        }
    }
}

/// Read a regular file of at most `limit` bytes. A FIFO, a device
/// (`/dev/zero`) or a folder is refused before it is opened, so a read
/// never blocks and never runs on without end; `what` says what the file
/// was meant to be in the error.
pub(crate) fn read_bytes(
    path: &Path,
    what: &'static str,
    limit: u64,
) -> Result<Vec<u8>, ReadError> {
    use std::io::Read;
    let io = |source: std::io::Error| ReadError::Io {
        file: path.to_path_buf(),
        what,
        source,
    };
    let refuse = |m: String| io(std::io::Error::new(std::io::ErrorKind::InvalidInput, m));
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(refuse(
            "not a regular file (a folder, FIFO or device); expected a file".into(),
        ));
    }
    if meta.len() > limit {
        return Err(refuse(format!(
            "{} bytes, more than the {limit} bytes a {what} may have",
            meta.len()
        )));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)
        .map_err(io)?
        .take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(refuse(format!(
            "grew past the {limit} bytes a {what} may have while it was read"
        )));
    }
    Ok(bytes)
}

/// Read a regular text file of at most [`TEXT_LIMIT`] bytes; `what` says
/// what it was meant to be in the error.
pub(crate) fn read_text(path: &Path, what: &'static str) -> Result<String, ReadError> {
    let bytes = read_bytes(path, what, TEXT_LIMIT)?;
    String::from_utf8(bytes).map_err(|e| ReadError::Io {
        file: path.to_path_buf(),
        what,
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()),
    })
}

/// Parse TOML text into `T`; `path` names it in the error.
pub(crate) fn parse_toml<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, ReadError> {
    toml::from_str(text).map_err(|e| ReadError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Read and parse a TOML file into `T`.
pub(crate) fn read_toml<T: DeserializeOwned>(
    path: &Path,
    what: &'static str,
) -> Result<T, ReadError> {
    parse_toml(&read_text(path, what)?, path)
}

/// Read a table whose variant is named by its field `tag` (`kind = "bumps"`)
/// into an enum whose derived `Deserialize` is externally tagged (derived
/// with `#[serde(remote = "Self")]`, passed as `inner`). serde's own
/// internally tagged enums buffer the table and so lose the field an error
/// is in ("invalid type: floating point `0.25`, expected usize"); this way
/// the error says which field, under which variant.
pub(crate) fn by_tag<'de, D, T>(
    d: D,
    tag: &'static str,
    inner: impl FnOnce(toml::Table) -> Result<T, toml::de::Error>,
) -> Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
{
    use serde::Deserialize as _;
    use serde::de::Error as _;
    let mut table = toml::Table::deserialize(d)?;
    let variant = match table.remove(tag) {
        Some(toml::Value::String(v)) => v,
        Some(other) => {
            return Err(D::Error::custom(format!(
                "field `{tag}`: expected a string, got {}",
                other.type_str()
            )));
        }
        None => return Err(D::Error::missing_field(tag)),
    };
    let mut outer = toml::Table::new();
    outer.insert(variant.clone(), toml::Value::Table(table));
    inner(outer).map_err(|e| {
        let text = e.to_string();
        let msg = text.trim_end();
        D::Error::custom(match msg.rsplit_once("\nin `") {
            Some((what, field)) => format!(
                "field `{}` (with {tag} = \"{variant}\"): {what}",
                field.trim_end_matches('`')
            ),
            None => format!("{tag} = \"{variant}\": {msg}"),
        })
    })
}

/// Read a number or a list of numbers as a list (`torque = 0.3` is
/// `torque = [0.3]`): per-wheel fields written once for every wheel.
pub(crate) fn one_or_many<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    struct V;
    impl<'de> serde::de::Visitor<'de> for V {
        type Value = Vec<f64>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a number or a list of numbers")
        }
        fn visit_f64<E>(self, v: f64) -> Result<Vec<f64>, E> {
            Ok(vec![v])
        }
        fn visit_i64<E>(self, v: i64) -> Result<Vec<f64>, E> {
            Ok(vec![v as f64])
        }
        fn visit_u64<E>(self, v: u64) -> Result<Vec<f64>, E> {
            Ok(vec![v as f64])
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut a: A) -> Result<Vec<f64>, A::Error> {
            let mut out = Vec::new();
            while let Some(x) = a.next_element::<f64>()? {
                out.push(x);
            }
            Ok(out)
        }
    }
    d.deserialize_any(V)
}

/// `impl Deserialize` for an enum derived with `#[serde(remote = "Self")]`
/// (externally tagged), reading it as a table tagged by field `$tag`
/// through [`by_tag`].
macro_rules! deserialize_by_tag {
    ($ty:ty, $tag:literal) => {
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                crate::input::by_tag(d, $tag, |t| <$ty>::deserialize(t))
            }
        }
    };
}
pub(crate) use deserialize_by_tag;

/// Checks of the values read from one file: each returns the value or a
/// [`FieldError`] naming the file and the field.
#[derive(Clone, Copy, Debug)]
pub struct Check<'a> {
    file: &'a Path,
}

impl<'a> Check<'a> {
    /// Checks of values from `file`.
    pub fn new(file: &'a Path) -> Self {
        Self { file }
    }

    /// The file the values come from.
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// The error for `field`.
    pub fn err(&self, field: impl Into<String>, expected: impl Into<String>) -> FieldError {
        FieldError {
            file: self.file.to_path_buf(),
            field: field.into(),
            expected: expected.into(),
        }
    }

    /// `Ok(())` if `ok`, else the error for `field` with `expected()`.
    pub fn ensure(
        &self,
        ok: bool,
        field: impl Into<String>,
        expected: impl FnOnce() -> String,
    ) -> Result<(), FieldError> {
        if ok {
            Ok(())
        } else {
            Err(self.err(field, expected()))
        }
    }

    /// A finite number.
    pub fn finite(&self, field: &str, v: f64) -> Result<f64, FieldError> {
        self.ensure(v.is_finite(), field, || format!("a finite number, got {v}"))?;
        Ok(v)
    }

    /// A finite number > 0; `what` names it in the error ("a positive
    /// {what}, got v": "number", "length in m").
    pub fn positive(&self, field: &str, v: f64, what: &str) -> Result<f64, FieldError> {
        self.ensure(v.is_finite() && v > 0.0, field, || {
            format!("a positive {what}, got {v}")
        })?;
        Ok(v)
    }

    /// A finite number >= 0 ("a {what} >= 0, got v": "number", "density").
    pub fn non_negative(&self, field: &str, v: f64, what: &str) -> Result<f64, FieldError> {
        self.ensure(v.is_finite() && v >= 0.0, field, || {
            format!("a {what} >= 0, got {v}")
        })?;
        Ok(v)
    }

    /// A number in `range` (NaN is never in it); `what` is the expectation
    /// ("a physics step in [1e-5, 0.01] s").
    pub fn in_range(
        &self,
        field: &str,
        v: f64,
        range: RangeInclusive<f64>,
        what: &str,
    ) -> Result<f64, FieldError> {
        self.ensure(range.contains(&v), field, || format!("{what}, got {v}"))?;
        Ok(v)
    }

    /// One of the `known` names.
    pub fn one_of<'n>(
        &self,
        field: &str,
        name: &'n str,
        known: &[&str],
    ) -> Result<&'n str, FieldError> {
        self.ensure(known.contains(&name), field, || {
            format!("one of {}, got `{name}`", known.join(", "))
        })?;
        Ok(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_file_field_and_value() {
        let c = Check::new(Path::new("s.toml"));
        assert_eq!(c.finite("a", 1.5), Ok(1.5));
        let e = c.finite("a.b", f64::NAN).unwrap_err().to_string();
        assert_eq!(e, "s.toml: field `a.b`: expected a finite number, got NaN");
        assert!(c.positive("x", 0.0, "length in m").is_err());
        assert!(c.positive("x", f64::INFINITY, "number").is_err());
        assert_eq!(c.non_negative("x", 0.0, "number"), Ok(0.0));
        assert!(c.non_negative("x", -1e-12, "number").is_err());
        assert!(c.in_range("x", f64::NAN, 0.0..=1.0, "a fraction").is_err());
        assert_eq!(c.in_range("x", 1.0, 0.0..=1.0, "a fraction"), Ok(1.0));
        let e = c.one_of("mode", "fast", &["torque", "speed"]).unwrap_err();
        assert_eq!(e.expected, "one of torque, speed, got `fast`");
    }

    #[test]
    fn read_errors_name_the_file() {
        let p = Path::new("/nonexistent/x.toml");
        let e = read_toml::<toml::Value>(p, "scenario")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("/nonexistent/x.toml: cannot read scenario:"),
            "{e}"
        );
        let e = parse_toml::<toml::Value>("a = ", p)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("/nonexistent/x.toml: ") && e.contains("line 1"),
            "{e}"
        );
    }
}
