//! The memory budget: every grid, image and generator asks here before it
//! allocates, with overflow-safe sizes, so a hostile or mistaken input (a
//! header declaring 100000 x 100000 samples, a fractal with octaves far
//! below the grid spacing) is refused with an error naming its file and
//! field instead of aborting the process.
//!
//! The budget is 2 GiB unless `TERRASIM_MEMORY_BUDGET` says otherwise (a
//! byte count with an optional K, M or G suffix, powers of 1024).

use std::path::Path;

use crate::input::FieldError;

/// The default budget, bytes.
pub(crate) const DEFAULT_BYTES: u64 = 2 << 30;

/// What one height-grid sample costs over a run, bytes: the f64 height, the
/// contact hooks' copy, rapier's f32 heightfield, the hooks' block maxima
/// and parry's own per-cell data, rounded up.
pub(crate) const GRID_SAMPLE_BYTES: u64 = 48;

/// The budget in force, bytes.
pub(crate) fn limit() -> u64 {
    std::env::var("TERRASIM_MEMORY_BUDGET")
        .ok()
        .and_then(|v| parse(&v))
        .unwrap_or(DEFAULT_BYTES)
}

/// "512M", "2G", "1048576" -> bytes.
fn parse(v: &str) -> Option<u64> {
    let v = v.trim();
    let (num, shift) = match v.chars().last()? {
        'K' | 'k' => (&v[..v.len() - 1], 10),
        'M' | 'm' => (&v[..v.len() - 1], 20),
        'G' | 'g' => (&v[..v.len() - 1], 30),
        _ => (v, 0),
    };
    num.trim().parse::<u64>().ok()?.checked_mul(1 << shift)
}

fn mib(b: u64) -> String {
    format!("{:.0} MiB", b as f64 / (1u64 << 20) as f64)
}

/// `Ok` if `count` items of `bytes_each` bytes fit the budget; the error
/// names `file` and `field` and says what `what` would need. A `count`
/// that overflowed (`None`) is over any budget.
pub(crate) fn check(
    file: &Path,
    field: &str,
    what: &str,
    count: Option<u64>,
    bytes_each: u64,
) -> Result<(), FieldError> {
    let limit = limit();
    let need = count.and_then(|n| n.checked_mul(bytes_each));
    match need {
        Some(b) if b <= limit => Ok(()),
        _ => Err(FieldError {
            file: file.to_path_buf(),
            field: field.into(),
            expected: format!(
                "{what} within the memory budget of {} (TERRASIM_MEMORY_BUDGET); it would need {}",
                mib(limit),
                need.map_or("more than 16 EiB".into(), mib)
            ),
        }),
    }
}

/// `rows x cols` with overflow checked.
pub(crate) fn samples(rows: usize, cols: usize) -> Option<u64> {
    (rows as u64).checked_mul(cols as u64)
}

/// `Ok` if a height grid of `rows x cols` samples fits the budget.
pub(crate) fn check_grid(
    file: &Path,
    field: &str,
    rows: usize,
    cols: usize,
) -> Result<(), FieldError> {
    check(
        file,
        field,
        &format!("a {rows} x {cols} height grid"),
        samples(rows, cols),
        GRID_SAMPLE_BYTES,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_overflow_is_over_budget() {
        assert_eq!(parse("512M"), Some(512 << 20));
        assert_eq!(parse("2g"), Some(2 << 30));
        assert_eq!(parse("4096"), Some(4096));
        assert_eq!(parse("lots"), None);
        assert_eq!(parse("99999999999G"), None);
        let p = Path::new("t.toml");
        assert!(check_grid(p, "terrain.resolution", 1024, 1024).is_ok());
        let e = check(p, "shape", "a grid", samples(usize::MAX, 4), 8).unwrap_err();
        assert!(e.to_string().contains("more than 16 EiB"), "{e}");
        let e = check_grid(p, "terrain.resolution", 8193, 8193).unwrap_err();
        assert!(
            e.to_string().contains("t.toml: field `terrain.resolution`")
                && e.to_string().contains("memory budget"),
            "{e}"
        );
    }
}
