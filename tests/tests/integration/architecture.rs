//! `ARCHITECTURE.md` and the documents under `docs/` hold: every repository path they name exists, the
//! equation index has every equation (1)-(34) of the paper exactly once, every function or type it names is
//! defined in the file named before it, and no file of the repository cites a design document that is not in
//! the repository (or anything outside it). No processes, no DDS: plain file checks.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate is one level below the workspace root")
        .to_path_buf()
}

/// Top-level entries of the repository a backticked path may start with.
const TOP_DIRS: &[&str] = &[
    "docs",
    "launch_scripts",
    "msgs",
    "nodes",
    "params",
    "tests",
    "third_party",
    "urdf",
];

/// File endings that make a backticked `a/b.ext` a repository path even under an unknown first directory
/// (so a misspelt directory is reported, not skipped).
const SOURCE_ENDINGS: &[&str] = &[
    ".rs", ".md", ".yaml", ".toml", ".sh", ".py", ".urdf", ".msg",
];

/// Directories never searched: build output, virtual environments, generated results, vendored code.
const SKIP_DIRS: &[&str] = &[
    "target",
    "targets",
    "third_party",
    "out",
    "__pycache__",
    "node_modules",
];

/// `ARCHITECTURE.md` and every `docs/*.md`, as (path relative to the root, text).
fn documents() -> Vec<(String, String)> {
    let root = root();
    let mut docs = vec!["ARCHITECTURE.md".to_string()];
    if let Ok(dir) = std::fs::read_dir(root.join("docs")) {
        let mut more: Vec<String> = dir
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".md"))
            .map(|n| format!("docs/{n}"))
            .collect();
        more.sort();
        docs.extend(more);
    }
    docs.into_iter()
        .map(|d| {
            let text = std::fs::read_to_string(root.join(&d))
                .unwrap_or_else(|e| panic!("{d} must exist at the repository root: {e}"));
            (d, text)
        })
        .collect()
}

/// Inline code spans of one line (text between pairs of backticks).
fn code_spans(line: &str) -> Vec<&str> {
    line.split('`').skip(1).step_by(2).collect()
}

/// Lines outside fenced code blocks, with their 1-based numbers.
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// The repository path a code span names, if it names one: `nodes/control/src/impedance.rs`, `params/`,
/// `README.md`. Topic names (`/clock`), templates (`/{arm}/wrench`), globs, ROS type names
/// (`geometry_msgs/msg/TwistStamped`) and Rust paths (`coop_control::base`) are not repository paths.
fn repo_path(span: &str) -> Option<&str> {
    let s = span.trim();
    if s.is_empty()
        || s.starts_with('/')
        || s.chars()
            .any(|c| c.is_whitespace() || "{}<>*:$=()[],;\"'".contains(c))
    {
        return None;
    }
    let first = s.split('/').next().unwrap_or("");
    if s.contains('/') {
        if TOP_DIRS.contains(&first) || SOURCE_ENDINGS.iter().any(|e| s.ends_with(e)) {
            return Some(s);
        }
        return None;
    }
    // a bare name: only files of the root (README.md, Cargo.toml, ARCHITECTURE.md)
    let root_file = (s.ends_with(".md")
        && s.chars().next().is_some_and(|c| c.is_ascii_uppercase()))
        || s == "Cargo.toml"
        || s == "Cargo.lock";
    root_file.then_some(s)
}

#[test]
fn every_path_the_documents_name_exists() {
    let root = root();
    let mut missing = Vec::new();
    let mut checked = 0;
    for (doc, text) in documents() {
        for (n, line) in prose_lines(&text) {
            for span in code_spans(line) {
                if let Some(p) = repo_path(span) {
                    checked += 1;
                    if !root.join(p.trim_end_matches('/')).exists() {
                        missing.push(format!("{doc}:{n}: `{p}`"));
                    }
                }
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} repository paths found in the documents: is the parser still right?"
    );
    assert!(
        missing.is_empty(),
        "paths named in the documents that do not exist:\n  {}",
        missing.join("\n  ")
    );
}

/// One row of the equation index: equation number, line, implementation cell.
struct IndexRow {
    eq: u32,
    line: usize,
    implementation: String,
}

fn equation_index() -> Vec<IndexRow> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let mut in_index = false;
    let mut rows = Vec::new();
    for (n, line) in prose_lines(&text) {
        if line.starts_with("## ") {
            in_index = line.trim() == "## Equation index";
            continue;
        }
        if !in_index || !line.starts_with("| (") {
            continue;
        }
        let cells: Vec<&str> = line
            .trim()
            .trim_matches('|')
            .split('|')
            .map(str::trim)
            .collect();
        assert_eq!(
            cells.len(),
            3,
            "ARCHITECTURE.md:{n}: an index row has three cells (eq., in the paper, implemented by)"
        );
        let eq = cells[0]
            .trim_start_matches('(')
            .trim_end_matches(')')
            .parse::<u32>()
            .unwrap_or_else(|_| {
                panic!(
                    "ARCHITECTURE.md:{n}: '{}' is not an equation number",
                    cells[0]
                )
            });
        rows.push(IndexRow {
            eq,
            line: n,
            implementation: cells[2].to_string(),
        });
    }
    assert!(
        !rows.is_empty(),
        "ARCHITECTURE.md has no '## Equation index' table"
    );
    rows
}

#[test]
fn the_equation_index_has_every_equation_once() {
    let mut count: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for r in equation_index() {
        count.entry(r.eq).or_default().push(r.line);
    }
    let mut problems = Vec::new();
    for eq in 1..=34 {
        match count.get(&eq).map(Vec::len) {
            Some(1) => {}
            None => problems.push(format!("({eq}) is missing")),
            Some(_) => problems.push(format!("({eq}) appears on lines {:?}", count[&eq])),
        }
    }
    for (eq, lines) in &count {
        if !(1..=34).contains(eq) {
            problems.push(format!(
                "({eq}) on lines {lines:?} is not an equation of the paper"
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "equation index:\n  {}",
        problems.join("\n  ")
    );
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Is `name` defined in `source` (as a function, type, trait, constant or module)?
fn defines(source: &str, name: &str) -> bool {
    [
        "fn", "struct", "enum", "trait", "type", "const", "static", "mod",
    ]
    .iter()
    .any(|kw| {
        let pat = format!("{kw} {name}");
        source.match_indices(&pat).any(|(i, _)| {
            let before = source[..i].chars().next_back();
            let after = source[i + pat.len()..].chars().next();
            !before.is_some_and(is_ident_char) && !after.is_some_and(is_ident_char)
        })
    })
}

#[test]
fn every_function_in_the_equation_index_is_defined_in_its_file() {
    let root = root();
    let mut problems = Vec::new();
    let mut pairs = 0;
    for r in equation_index() {
        let mut file: Option<(String, String)> = None;
        let mut named = 0;
        for span in code_spans(&r.implementation) {
            if let Some(p) = repo_path(span) {
                match std::fs::read_to_string(root.join(p)) {
                    Ok(text) => file = Some((p.to_string(), text)),
                    Err(e) => {
                        problems.push(format!(
                            "({}) line {}: `{p}` cannot be read: {e}",
                            r.eq, r.line
                        ));
                        file = Some((p.to_string(), String::new()));
                    }
                }
                continue;
            }
            let name = span.trim();
            if name.is_empty() || !name.chars().all(|c| is_ident_char(c) || c == ':') {
                problems.push(format!(
                    "({}) line {}: `{name}` is neither a path nor a function or type name",
                    r.eq, r.line
                ));
                continue;
            }
            let Some((path, source)) = &file else {
                problems.push(format!(
                    "({}) line {}: `{name}` comes before any file (write the file first)",
                    r.eq, r.line
                ));
                continue;
            };
            named += 1;
            pairs += 1;
            for segment in name.split("::").filter(|s| !s.is_empty()) {
                if !defines(source, segment) {
                    problems.push(format!(
                        "({}) line {}: `{segment}` (of `{name}`) is not defined in `{path}`",
                        r.eq, r.line
                    ));
                }
            }
        }
        let excused = r.implementation.contains("analysis only")
            || r.implementation.contains("not implemented")
            || r.implementation.contains("not integrated");
        if named == 0 && !excused {
            problems.push(format!(
                "({}) line {}: names no function or type and does not say why (analysis only / not implemented)",
                r.eq, r.line
            ));
        }
    }
    assert!(
        pairs > 30,
        "only {pairs} (file, function) pairs in the equation index"
    );
    assert!(
        problems.is_empty(),
        "equation index:\n  {}",
        problems.join("\n  ")
    );
}

/// Every file of the repository outside build output, virtual environments and vendored code.
fn repository_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let path = e.path();
        let Ok(kind) = e.file_type() else { continue };
        if kind.is_dir() {
            if !name.starts_with('.') && !SKIP_DIRS.contains(&name.as_str()) {
                repository_files(&path, out);
            }
        } else if kind.is_file() && !name.ends_with(".pyc") {
            out.push(path);
        }
    }
}

#[test]
fn nothing_cites_a_document_outside_the_repository() {
    let root = root();
    let mut files = Vec::new();
    repository_files(&root, &mut files);
    assert!(
        files.len() > 100,
        "only {} files found under {}",
        files.len(),
        root.display()
    );
    // built from pieces so that this file does not cite them itself
    let documents = [
        ["DESIGN", ".md"].concat(),
        ["nodes_protocol", ".md"].concat(),
    ];
    let outside = ["..", "/shared"].concat();
    let present = |doc: &str| {
        files
            .iter()
            .any(|f| f.file_name().is_some_and(|n| n.to_string_lossy() == doc))
    };
    let mut problems = Vec::new();
    for f in &files {
        let Ok(bytes) = std::fs::read(f) else {
            continue;
        };
        if bytes.contains(&0) {
            continue; // binary
        }
        let text = String::from_utf8_lossy(&bytes);
        let rel = f.strip_prefix(&root).unwrap_or(f).display().to_string();
        for (n, line) in text.lines().enumerate() {
            for doc in &documents {
                if line.contains(doc.as_str()) && !present(doc) {
                    problems.push(format!(
                        "{rel}:{}: cites {doc}, which is not in the repository",
                        n + 1
                    ));
                }
            }
            if line.contains(&outside) {
                problems.push(format!("{rel}:{}: cites {outside}", n + 1));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "citations of documents outside the repository:\n  {}",
        problems.join("\n  ")
    );
}

#[test]
fn the_path_parser_tells_paths_from_other_code() {
    assert_eq!(
        repo_path("nodes/control/src/impedance.rs"),
        Some("nodes/control/src/impedance.rs")
    );
    assert_eq!(repo_path("params/"), Some("params/"));
    assert_eq!(repo_path("README.md"), Some("README.md"));
    assert_eq!(
        repo_path("node/control/src/typo.rs"),
        Some("node/control/src/typo.rs")
    );
    for not_a_path in [
        "/clock",
        "/{arm}/joint_states",
        "geometry_msgs/msg/TwistStamped",
        "coop_control::base",
        "params/paper_*.yaml",
        "ros2 bag record -s mcap",
        "arm_step",
    ] {
        assert_eq!(repo_path(not_a_path), None, "{not_a_path}");
    }
    assert!(defines("pub fn arm_step<K>(", "arm_step"));
    assert!(defines("pub struct GraspDrift {", "GraspDrift"));
    assert!(!defines("pub fn arm_step_x(", "arm_step"));
    assert!(!defines("let x = arm_step(", "arm_step"));
}

/// Files under `dir` ending in `.rs`, recursively.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// `launch_scripts/test.sh` runs `cargo test --lib --test '*'`: a unit test in a binary's source, or in a
/// library whose Cargo.toml says `test = false`, would never run. Neither may hold one.
#[test]
fn no_test_hides_where_the_test_command_does_not_look() {
    let root = root();
    let mut offenders = vec![];
    let mut crates = vec![root.join("msgs"), root.join("tests")];
    for e in std::fs::read_dir(root.join("nodes")).unwrap() {
        let p = e.unwrap().path();
        if p.join("Cargo.toml").exists() {
            crates.push(p);
        }
    }
    for c in crates {
        let manifest = std::fs::read_to_string(c.join("Cargo.toml")).unwrap();
        let lib_untested = manifest
            .split("[lib]")
            .nth(1)
            .and_then(|lib| lib.split("\n[").next())
            .is_some_and(|lib| lib.lines().any(|l| l.trim() == "test = false"));
        let mut files = vec![];
        if c.join("src").is_dir() {
            rust_files(&c.join("src"), &mut files);
        }
        for f in files {
            let rel = f.strip_prefix(&c).unwrap().to_string_lossy().to_string();
            let is_bin = rel == "src/main.rs" || rel.starts_with("src/bin/");
            if (is_bin || lib_untested) && std::fs::read_to_string(&f).unwrap().contains("#[test]")
            {
                offenders.push(f.strip_prefix(&root).unwrap().display().to_string());
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "unit tests where `cargo test --lib --test '*'` does not run them: {offenders:?}"
    );
}
