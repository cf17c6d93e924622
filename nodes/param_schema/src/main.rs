//! `param-schema --write | --check`: regenerates (or checks) every file the node schemas generate:
//! the nodes' `parameters_generated.rs`, the role-default files and the README's parameter tables.
//! Run from the workspace root (or pass `--root DIR`).

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut root = PathBuf::from(".");
    let mut write = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--write" => write = Some(true),
            "--check" => write = Some(false),
            "--root" => root = PathBuf::from(it.next().map(String::as_str).unwrap_or(".")),
            _ => {
                eprintln!("usage: param-schema --write | --check [--root DIR]");
                return ExitCode::from(2);
            }
        }
    }
    let Some(write) = write else {
        eprintln!("usage: param-schema --write | --check [--root DIR]");
        return ExitCode::from(2);
    };
    let generated = match coop_param_schema::generate(&root) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("param-schema: {e}");
            return ExitCode::from(2);
        }
    };
    let stale = coop_param_schema::stale(&root, &generated);
    if write {
        for g in generated.iter().filter(|g| stale.contains(&g.path)) {
            if let Err(e) = std::fs::write(root.join(&g.path), &g.text) {
                eprintln!("param-schema: {}: {e}", g.path);
                return ExitCode::FAILURE;
            }
            println!("wrote {}", g.path);
        }
        ExitCode::SUCCESS
    } else if stale.is_empty() {
        println!("{} generated files match their schemas", generated.len());
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "param-schema: not what the schemas give (run `cargo run -p coop_param_schema -- --write`): {}",
            stale.join(", ")
        );
        ExitCode::FAILURE
    }
}
