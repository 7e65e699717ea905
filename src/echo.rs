//! Showing a value that came from someone else's file: cut to a few hundred
//! characters and with control characters escaped, so that an error or a
//! report about a 10 MB override, or a metadata value holding terminal
//! escape sequences, prints a readable line and never drives the terminal.

/// The most characters of a value shown.
pub(crate) const SHOWN_MAX: usize = 200;

/// Whether `c` is shown escaped: control characters, and the bidirectional
/// overrides that reorder what a terminal displays.
fn escaped(c: char) -> bool {
    c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// Push `s` onto `out` as it may be printed: at most `max` characters
/// (then how many bytes it has), escaped where [`escaped`] says.
fn clip_into(out: &mut String, s: &str, max: usize) {
    for (n, c) in s.chars().enumerate() {
        if n == max {
            out.push_str(&format!("... ({} bytes in all)", s.len()));
            break;
        }
        if escaped(c) {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
}

/// `s` as it may be printed: at most [`SHOWN_MAX`] characters (then how
/// long the whole value is), control characters as Rust escapes (`\u{1b}`).
pub(crate) fn shown(s: &str) -> String {
    let mut out = String::with_capacity(s.len().min(4 * SHOWN_MAX));
    clip_into(&mut out, s, SHOWN_MAX);
    out
}

/// The longest line of a message shown, characters.
pub(crate) const LINE_MAX: usize = 2000;
/// The most lines of a message shown.
pub(crate) const LINES_MAX: usize = 40;

/// A message that may quote someone else's value (a parser's error with the
/// offending line, a field's "got ..."): every line cut to [`LINE_MAX`]
/// characters, at most [`LINES_MAX`] lines, control characters other than
/// the line breaks escaped. Short, clean messages pass unchanged.
pub(crate) fn message(s: &str) -> String {
    let fine = s.len() <= LINE_MAX && !s.chars().any(|c| c != '\n' && escaped(c));
    if fine {
        return s.to_string();
    }
    let mut out = String::new();
    for (k, line) in s.split('\n').enumerate() {
        if k == LINES_MAX {
            out.push_str(&format!("... ({} lines in all)", s.split('\n').count()));
            break;
        }
        if k > 0 {
            out.push('\n');
        }
        clip_into(&mut out, line, LINE_MAX);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_cut_and_escapes_neutralised() {
        assert_eq!(shown("plain value"), "plain value");
        let long = "x".repeat(10_000_000);
        let s = shown(&long);
        assert!(s.len() < 300, "{}", s.len());
        assert!(s.ends_with("(10000000 bytes in all)"), "{s}");
        let esc = shown("\x1b[2J\x1b]0;owned\x07tab\there\u{202e}");
        assert!(!esc.chars().any(escaped), "{esc}");
        assert!(esc.contains("\\u{1b}[2J") && esc.contains("\\t"), "{esc}");
        // Multi-byte characters are counted as characters, never cut inside.
        assert_eq!(shown(&"é".repeat(SHOWN_MAX)).chars().count(), SHOWN_MAX);
    }

    #[test]
    fn messages_keep_their_lines_but_not_a_huge_value() {
        let ok = "scenario.toml: field `dt`: expected a step\nsecond line";
        assert_eq!(message(ok), ok);
        let big = format!(
            "TOML parse error at line 1\n  |\n1 | v = \"{}\"\n  | ^",
            "y".repeat(5_000_000)
        );
        let m = message(&big);
        assert!(
            m.len() < LINE_MAX + 200 && m.lines().count() == 4,
            "{}",
            m.len()
        );
        assert!(m.contains(" bytes in all)"), "{m}");
        assert!(!message("a\x1b[2Jb\n").contains('\x1b'));
        assert!(message(&"line\n".repeat(1000)).lines().count() <= LINES_MAX + 1);
    }
}
