//! The documentation against what it documents: the scenario reference
//! (docs/scenarios.md) against the scenario schema, every link of the README
//! and the book against the files, the README against its length and its
//! two commands, and its code against code that compiles and runs.

mod common;

use std::collections::{BTreeMap, BTreeSet};

use terrasim::scenario::Scenario;

/// The ```toml blocks of a Markdown text.
fn toml_blocks(md: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur: Option<String> = None;
    for line in md.lines() {
        match (&mut cur, line.trim_start()) {
            (None, l) if l.starts_with("```toml") => cur = Some(String::new()),
            (Some(_), "```") => out.push(cur.take().unwrap()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            _ => {}
        }
    }
    out
}

/// The variant tags of the scenario's tagged tables.
const TAGS: [&str; 3] = ["kind", "mode", "shape"];

/// A table's place in a scenario: its key path, `[]` for an element of an
/// array of tables, `{tag=value}` for a tagged table's variant.
fn qualified(path: &str, t: &toml::Table) -> String {
    let tag = TAGS.iter().find_map(|k| {
        t.get(*k)
            .and_then(|v| v.as_str())
            .map(|v| format!("{{{k}={v}}}"))
    });
    format!("{path}{}", tag.unwrap_or_default())
}

/// Every table of `v` (inline, nested, in arrays): (qualified path, the
/// path of keys and indices to reach it).
fn tables(path: &str, route: Vec<Step>, t: &toml::Table, out: &mut Vec<(String, Vec<Step>)>) {
    let q = qualified(path, t);
    out.push((q.clone(), route.clone()));
    for (k, v) in t {
        let p = if q.is_empty() {
            k.clone()
        } else {
            format!("{q}.{k}")
        };
        match v {
            toml::Value::Table(inner) => {
                let mut r = route.clone();
                r.push(Step::Key(k.clone()));
                tables(&p, r, inner, out);
            }
            toml::Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    if let toml::Value::Table(inner) = e {
                        let mut r = route.clone();
                        r.push(Step::Key(k.clone()));
                        r.push(Step::Index(i));
                        tables(&format!("{p}[]"), r, inner, out);
                    }
                }
            }
            _ => {}
        }
    }
}

#[derive(Clone, Debug)]
enum Step {
    Key(String),
    Index(usize),
}

fn reach<'a>(t: &'a mut toml::Table, route: &[Step]) -> &'a mut toml::Table {
    let mut v = t;
    let mut i = 0;
    while i < route.len() {
        let Step::Key(k) = &route[i] else {
            unreachable!()
        };
        match (v.get_mut(k).unwrap(), route.get(i + 1)) {
            (toml::Value::Array(a), Some(Step::Index(n))) => {
                v = a[*n].as_table_mut().unwrap();
                i += 2;
            }
            (toml::Value::Table(inner), _) => {
                v = inner;
                i += 1;
            }
            other => panic!("{other:?}"),
        }
    }
    v
}

/// Keys each qualified table shows in `t`.
fn documented(t: &toml::Table, into: &mut BTreeMap<String, BTreeSet<String>>) {
    let mut all = Vec::new();
    tables("", vec![], t, &mut all);
    let mut copy = t.clone();
    for (q, route) in all {
        let keys = reach(&mut copy, &route).keys().cloned();
        into.entry(q).or_default().extend(keys);
    }
}

fn parse(t: &toml::Table) -> Result<Scenario, String> {
    let text = toml::to_string(t).unwrap();
    Scenario::parse(&text, &common::repo("scenarios/reference.toml")).map_err(|e| e.to_string())
}

/// The keys the schema accepts in the table at `route` of scenario `t`, from
/// its answer to a key it does not know; None if it took the key (a table
/// of free names).
fn accepted(t: &toml::Table, route: &[Step]) -> Option<BTreeSet<String>> {
    let mut probe = t.clone();
    reach(&mut probe, route).insert("zzz_probe".into(), toml::Value::String("x".into()));
    let e = match parse(&probe) {
        Ok(_) => return None,
        Err(e) => e,
    };
    let at = e
        .find("unknown field `zzz_probe`")
        .unwrap_or_else(|| panic!("the probe at {route:?} was refused for another reason: {e}"));
    let rest = &e[at..];
    let rest = &rest[..rest.find('\n').unwrap_or(rest.len())];
    Some(
        rest.split('`')
            .skip(3)
            .step_by(2)
            .map(str::to_string)
            .collect(),
    )
}

/// Keys the schema accepts that its error message does not list, by the
/// table's qualified path prefix, and the tables they are refused in: the
/// terrain's `origin` is read apart from the heights' variant
/// (src/terrain/spec.rs), and a GeoTIFF places itself. Shown once for all
/// the kinds it goes with.
const UNLISTED: [(&str, &str, &str); 1] = [("terrain{", "origin", "terrain{kind=geotiff}")];

#[test]
fn the_scenario_reference_shows_every_key_the_schema_accepts_and_no_other() {
    let md = std::fs::read_to_string(common::repo("docs/scenarios.md")).unwrap();
    let blocks = toml_blocks(&md);
    assert!(blocks.len() > 10, "{} blocks", blocks.len());
    // Every key line says what it is.
    for b in &blocks {
        for line in b.lines() {
            let l = line.trim();
            let is_key = !l.is_empty() && !l.starts_with('#') && !l.starts_with('[');
            assert!(!is_key || l.contains(" # "), "undocumented line: {l}");
        }
    }
    let base: toml::Table = toml::from_str(&blocks[0]).unwrap();
    let mut docs: Vec<toml::Table> = vec![base.clone()];
    for b in &blocks[1..] {
        let part: toml::Table = toml::from_str(b).unwrap_or_else(|e| panic!("{e}\n{b}"));
        let mut merged = base.clone();
        merged.extend(part);
        docs.push(merged);
    }
    let mut shown = BTreeMap::new();
    for d in &docs {
        documented(d, &mut shown);
    }
    let mut missing = Vec::new();
    let mut probed = 0;
    for d in &docs {
        // Every key shown exists and every value shown is valid.
        parse(d).unwrap_or_else(|e| panic!("{e}\n{}", toml::to_string(d).unwrap()));
        let mut all = Vec::new();
        tables("", vec![], d, &mut all);
        for (q, route) in all {
            let Some(mut keys) = accepted(d, &route) else {
                // A table of free names (grey level -> surface).
                assert!(q.ends_with("label_image.labels"), "{q} takes any key");
                continue;
            };
            probed += 1;
            let mut have = shown.get(&q).cloned().unwrap_or_default();
            for (prefix, k, not_in) in UNLISTED {
                if q.starts_with(prefix) && q != not_in {
                    keys.insert(k.into());
                    let anywhere = shown
                        .iter()
                        .any(|(p, ks)| p.starts_with(prefix) && ks.contains(k));
                    if anywhere {
                        have.insert(k.into());
                    }
                }
            }
            for k in keys.difference(&have) {
                missing.push(if q.is_empty() {
                    k.clone()
                } else {
                    format!("{q}.{k}")
                });
            }
        }
    }
    missing.sort();
    missing.dedup();
    assert!(probed > 30, "{probed} tables probed");
    assert!(
        missing.is_empty(),
        "keys the schema accepts that docs/scenarios.md does not show:\n{}",
        missing.join("\n")
    );
}

/// Every relative link of the README and the book names a file that exists.
#[test]
fn every_link_of_the_readme_and_the_book_resolves() {
    let mut pages = vec![common::repo("README.md")];
    for e in std::fs::read_dir(common::repo("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            pages.push(p);
        }
    }
    let mut broken = Vec::new();
    for page in &pages {
        let text = std::fs::read_to_string(page).unwrap();
        for (i, _) in text.match_indices("](") {
            let rest = &text[i + 2..];
            let target = &rest[..rest.find(')').unwrap()];
            if target.starts_with("http") || target.starts_with('#') {
                continue;
            }
            let file = target.split('#').next().unwrap();
            if !page.parent().unwrap().join(file).exists() {
                broken.push(format!("{}: {target}", page.display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// The README is a front door: at most 200 lines, with the two commands a
/// fresh machine needs, the test command the one CI runs.
#[test]
fn the_readme_is_a_front_door() {
    let readme = std::fs::read_to_string(common::repo("README.md")).unwrap();
    let n = readme.lines().count();
    assert!(n <= 200, "README.md has {n} lines");
    assert!(readme.contains("\n    cargo run --release -- run\n"));
    assert!(readme.contains("\n    cargo test\n"));
    let ci = std::fs::read_to_string(common::repo(".ci/run")).unwrap();
    assert!(
        ci.lines().any(|l| l.trim() == "cargo test --locked"),
        "{ci}"
    );
}

/// The README's example, as it stands there, is this test's body: it
/// compiles and runs (its scenario path is the repository's).
#[test]
fn the_readme_example_runs() -> Result<(), Box<dyn std::error::Error>> {
    // README example begins
    use std::sync::Arc;
    use terrasim::sim::{Model, Sim};

    let path = std::path::Path::new("scenarios/straight_dry.toml");
    let model = Arc::new(Model::load(path, &["duration=5.0"])?);
    let mut sim = Sim::new(model, None)?;
    sim.step_n(2000)?;
    let branch = sim.snapshot(); // everything that changes, copied
    sim.set_torques(0, &[-0.5])?; // brake from the next tick
    sim.step_n(1000)?;
    println!("{:.2} m/s", sim.robot(0).velocity()[0]);
    sim.restore(&branch)?; // and on, bit for bit, as before
    // README example ends
    assert_eq!(sim.tick(), 2000);
    Ok(())
}

/// The README's code block is the body of [`the_readme_example_runs`], line
/// for line (comments' spacing aside).
#[test]
fn the_readme_example_is_the_tested_one() {
    let norm = |s: &str| -> Vec<String> {
        s.lines()
            .map(|l| l.split("//").next().unwrap().trim().to_string())
            .filter(|l| !l.is_empty())
            .collect()
    };
    let readme = std::fs::read_to_string(common::repo("README.md")).unwrap();
    let a = readme.find("```rust\n").unwrap() + 8;
    let block = &readme[a..a + readme[a..].find("```").unwrap()];
    let me = include_str!("docs.rs");
    let s = me.find("// README example begins").unwrap();
    let e = me.find("// README example ends").unwrap();
    let body = &me[s..e];
    let body = &body[body.find('\n').unwrap()..];
    assert_eq!(norm(block), norm(body));
}

/// Every Rust source file under `dir`, as text.
fn sources(dir: &std::path::Path, out: &mut String) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push_str(&std::fs::read_to_string(&p).unwrap());
        }
    }
}

/// Names docs/ARCHITECTURE.md may use that live in other crates or papers.
const FOREIGN: [&str; 8] = [
    "PhysicsWorld",
    "Context",
    "DVec3",
    "DMat3",
    "mjModel",
    "mjData",
    "System",
    "Arc",
];

/// docs/ARCHITECTURE.md is true to the code: every path it names exists,
/// every item (`Type`, `Type::method`, `module::Item`) is defined, and
/// every top-level module of the crate is in its module map.
#[test]
fn the_architecture_page_names_only_what_exists() {
    let page = std::fs::read_to_string(common::repo("docs/ARCHITECTURE.md")).unwrap();
    let mut src = String::new();
    sources(&common::repo("src"), &mut src);
    let defines = |name: &str| {
        ["fn", "struct", "enum", "trait", "type", "const", "mod"]
            .iter()
            .any(|k| src.contains(&format!("{k} {name}")))
    };
    let ident = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_alphanumeric() || c == '_');
    let mut wrong = Vec::new();
    // In the tick's diagram (a code block) every `a::b` path is an item.
    let mut in_code = false;
    for line in page.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            for word in line.split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':')) {
                let word = word.trim_matches(':');
                let parts: Vec<&str> = word.split("::").collect();
                if parts.len() > 1
                    && parts.iter().all(|p| ident(p))
                    && !defines(parts[parts.len() - 1])
                {
                    wrong.push(format!("no item `{word}` (in the diagram)"));
                }
            }
            continue;
        }
        // A module map row's files are in its folder.
        let folder = line
            .strip_prefix("| `")
            .and_then(|r| r.split('`').next())
            .filter(|f| f.ends_with('/'))
            .map(|f| common::repo("src").join(f));
        for (i, tok) in line.split('`').enumerate() {
            if i % 2 == 0 || tok.contains(' ') || tok.contains('*') || tok.contains('=') {
                continue;
            }
            let t = tok.trim_end_matches("()");
            let file_like = t.contains('/')
                || [".rs", ".md", ".toml", ".urdf", ".json", ".sh", ".py"]
                    .iter()
                    .any(|x| t.ends_with(x));
            if file_like {
                let mut places = vec![common::repo(t), common::repo("src").join(t)];
                places.extend(folder.iter().map(|f| f.join(t)));
                if !places.iter().any(|p| p.exists()) && !t.contains("NAME") {
                    wrong.push(format!("no file `{t}`"));
                }
            } else if t.contains("::") {
                let parts: Vec<&str> = t.split("::").collect();
                if parts.iter().all(|p| ident(p)) && !defines(parts[parts.len() - 1]) {
                    wrong.push(format!("no item `{t}`"));
                }
            } else if ident(t)
                && t.chars().next().unwrap().is_ascii_uppercase()
                && t.chars().any(|c| c.is_ascii_lowercase())
                && !FOREIGN.contains(&t)
                && !defines(t)
            {
                wrong.push(format!("no type `{t}`"));
            }
        }
    }
    // Every top-level module is in the map.
    for e in std::fs::read_dir(common::repo("src")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().to_string();
        let row = if p.is_dir() {
            format!("| `{name}/`")
        } else {
            format!("| `{name}`")
        };
        if name != "main.rs" && !page.contains(&row) {
            wrong.push(format!("`{name}` is not in the module map"));
        }
    }
    assert!(
        wrong.is_empty(),
        "docs/ARCHITECTURE.md:\n{}",
        wrong.join("\n")
    );
}
