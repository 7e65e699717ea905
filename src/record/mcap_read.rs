//! Reading a recording that may come from anyone (`run --from`, `diff`):
//! the magic at both ends checked, and every summary index checked against
//! the file's length before the mcap crate follows it (mcap 0.26 adds an
//! index's offset and length unchecked and panics when they overflow).

use std::collections::BTreeMap;

/// The magic an MCAP file starts and ends with.
pub(crate) const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Whether `bytes` start and end with the MCAP magic (else why not).
pub(crate) fn check_magic(bytes: &[u8]) -> Result<(), String> {
    if !bytes.starts_with(MAGIC) {
        return Err("it does not start with the MCAP magic (not an MCAP file, or corrupt)".into());
    }
    if bytes.len() < 2 * MAGIC.len() || !bytes.ends_with(MAGIC) {
        return Err(
            "it does not end with the MCAP magic (a recording cut short, or corrupt)".into(),
        );
    }
    Ok(())
}

/// Whether the record at `offset`, `length` bytes long, lies inside a file
/// of `len` bytes.
fn inside(len: usize, offset: u64, length: u64) -> bool {
    offset
        .checked_add(length)
        .is_some_and(|end| end <= len as u64)
}

/// `Ok` if an index's record lies inside the file, else why not.
fn check_index(bytes: &[u8], offset: u64, length: u64) -> Result<(), String> {
    if inside(bytes.len(), offset, length) {
        return Ok(());
    }
    Err(format!(
        "its index points past the end of the file (offset {offset}, length {length}, file {} bytes)",
        bytes.len()
    ))
}

/// The summary section, if the file has one.
pub(crate) fn summary(bytes: &[u8]) -> Result<Option<mcap::Summary>, String> {
    check_magic(bytes)?;
    mcap::Summary::read(bytes).map_err(|e| format!("unreadable MCAP ({e})"))
}

/// One attachment's bytes, its index checked first.
pub(crate) fn attachment(
    bytes: &[u8],
    index: &mcap::records::AttachmentIndex,
) -> Result<Vec<u8>, String> {
    check_index(bytes, index.offset, index.length)?;
    let a = mcap::read::attachment(bytes, index).map_err(|e| e.to_string())?;
    if a.name != index.name {
        return Err(format!(
            "its index names it `{}` but the record `{}`",
            crate::echo::shown(&index.name),
            crate::echo::shown(&a.name)
        ));
    }
    Ok(a.data.into_owned())
}

/// One metadata record's entries, its index checked first.
pub(crate) fn metadata(
    bytes: &[u8],
    index: &mcap::records::MetadataIndex,
) -> Result<BTreeMap<String, String>, String> {
    check_index(bytes, index.offset, index.length)?;
    let m = mcap::read::metadata(bytes, index).map_err(|e| e.to_string())?;
    Ok(m.metadata)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indexes_past_the_end_or_overflowing_are_refused() {
        assert!(inside(100, 10, 90));
        assert!(!inside(100, 10, 91));
        assert!(!inside(100, u64::MAX - 15, 32));
        let i = mcap::records::MetadataIndex {
            offset: u64::MAX - 15,
            length: 32,
            name: "terrasim".into(),
        };
        let e = metadata(&[0; 64], &i).unwrap_err();
        assert!(e.contains("past the end"), "{e}");
    }

    #[test]
    fn magic_at_both_ends() {
        let mut ok = MAGIC.to_vec();
        ok.extend_from_slice(MAGIC);
        assert!(check_magic(&ok).is_ok());
        let mut bad = ok.clone();
        bad[1] = b'X';
        assert!(check_magic(&bad).unwrap_err().contains("start"));
        assert!(check_magic(&ok[..12]).is_err());
    }
}
