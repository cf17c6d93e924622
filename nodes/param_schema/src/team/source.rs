//! Experiment sources (`params/experiments/<name>.yaml`): a ROS 2 parameter file with the team it names
//! (`team:`, and optionally `internal_wrench_team:`), expanded into the file every tool loads by writing
//! each node's team facts ([`Team::facts`]) into its section.

use std::path::Path;

use serde_yaml::Value;

use super::{err, load_resolved, resolve, NodeFacts, Team, TeamError};

/// The top-level keys of an experiment source that are not node sections (dropped from the expansion):
/// `team` (the team), `internal_wrench_team` (optional: the team whose grasps the internal wrench node is
/// told instead of the team's estimates, e.g. the unperturbed team whose grasps are the world's true ones,
/// so that `/object/internal_wrench` is the stress the object feels).
pub const SOURCE_KEYS: [&str; 2] = ["team", "internal_wrench_team"];

/// The team an experiment source names under `key` (one of [`SOURCE_KEYS`]: a file, or a mapping with
/// `extends:`), read from `source` (the source's path, for relative names and errors); `None` if absent.
pub fn source_team_at(source: &Path, doc: &Value, key: &str) -> Result<Option<Team>, TeamError> {
    let Some(t) = doc.get(key) else {
        return Ok(None);
    };
    let v = match t {
        Value::String(f) => {
            let dir = source.parent().unwrap_or(Path::new("."));
            load_resolved(&dir.join(f), 0)?
        }
        Value::Mapping(_) => resolve(t.clone(), source, 0)?,
        _ => {
            return Err(err(
                source,
                format!("{key}: a file name or a mapping is needed"),
            ))
        }
    };
    Team::from_value(&v, source).map(Some)
}

/// The team an experiment source names (its top-level `team:`: a file, or a mapping with `extends:`),
/// read from `source` (the source's path, for relative names and errors).
pub fn source_team(source: &Path, doc: &Value) -> Result<Team, TeamError> {
    source_team_at(source, doc, "team")?.ok_or_else(|| {
        err(
            source,
            "an experiment source needs a top-level 'team:' (a team description's file, or a mapping with extends:)",
        )
    })
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Mapping(m) => {
            for (k, v) in m {
                let k = k.as_str().unwrap_or("");
                let name = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, v, out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// A top-level key of the text's line, if the line is one (`/arm1/arm:`, `team:`).
fn top_key(line: &str) -> Option<&str> {
    if line.starts_with([' ', '\t', '#', '-']) || line.trim().is_empty() {
        return None;
    }
    let k = line.split(':').next()?.trim();
    Some(k.trim_matches(|c| c == '"' || c == '\''))
}

/// The experiment source's text with its [`SOURCE_KEYS`] blocks replaced by the team's parameters, written
/// into each node's section (dotted names, after its `ros__parameters:` line; a section the source lacks is
/// appended); the internal wrench node's from `internal_wrench_team` where given (the same arms in the same
/// order). `source` names the file in errors. Refused: a source that sets a team parameter itself.
pub fn expand(
    source: &Path,
    text: &str,
    team: &Team,
    internal_wrench_team: Option<&Team>,
) -> Result<String, TeamError> {
    let doc: Value = serde_yaml::from_str(text).map_err(|e| err(source, format!("YAML: {e}")))?;
    let top = doc
        .as_mapping()
        .ok_or_else(|| err(source, "the top level must be a mapping of node names"))?;
    let mut facts = team.facts();
    if let Some(iw) = internal_wrench_team {
        let names = |t: &Team| t.arms.iter().map(|a| a.name.clone()).collect::<Vec<_>>();
        if names(iw) != names(team) {
            return Err(err(
                source,
                format!(
                    "internal_wrench_team has the arms {:?}, the team {:?}",
                    names(iw),
                    names(team)
                ),
            ));
        }
        let theirs = iw
            .facts()
            .into_iter()
            .find(|f| f.node == "/internal_wrench");
        let mine = facts.iter_mut().find(|f| f.node == "/internal_wrench");
        if let (Some(theirs), Some(mine)) = (theirs, mine) {
            *mine = theirs;
        }
    }
    for f in &facts {
        let Some(sec) = top.get(f.node.as_str()) else {
            continue;
        };
        let mut set = vec![];
        flatten(
            "",
            sec.get("ros__parameters").unwrap_or(&Value::Null),
            &mut set,
        );
        for (name, _) in &f.params {
            if set.contains(name) {
                return Err(err(
                    source,
                    format!(
                        "{} sets {name}, a team fact: write it in the team description, not here",
                        f.node
                    ),
                ));
            }
        }
    }
    let lines: Vec<&str> = text.lines().collect();
    let mut out = String::new();
    let mut done = vec![false; facts.len()];
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        match top_key(line) {
            Some(k) if SOURCE_KEYS.contains(&k) => {
                // drop the team block: up to the next top-level key or comment
                i += 1;
                while i < lines.len() && top_key(lines[i]).is_none() && !lines[i].starts_with('#') {
                    i += 1;
                }
                continue;
            }
            Some(node) => {
                out += line;
                out += "\n";
                if let Some(k) = facts.iter().position(|f| f.node == node) {
                    // copy up to its ros__parameters line, then the facts at the parameters' indent
                    i += 1;
                    while i < lines.len() && lines[i].trim() != "ros__parameters:" {
                        if top_key(lines[i]).is_some() {
                            return Err(err(source, format!("{node}: no 'ros__parameters:' line")));
                        }
                        out += lines[i];
                        out += "\n";
                        i += 1;
                    }
                    let Some(rp) = lines.get(i) else {
                        return Err(err(source, format!("{node}: no 'ros__parameters:' line")));
                    };
                    out += rp;
                    out += "\n";
                    let indent = lines[i + 1..]
                        .iter()
                        .find(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
                        .filter(|l| top_key(l).is_none())
                        .map(|l| l.len() - l.trim_start().len())
                        .unwrap_or(rp.len() - rp.trim_start().len() + 2);
                    out += &fact_lines(&facts[k], indent);
                    done[k] = true;
                }
            }
            None => {
                out += line;
                out += "\n";
            }
        }
        i += 1;
    }
    for (f, _) in facts.iter().zip(&done).filter(|(_, d)| !**d) {
        out += &format!("{}:\n  ros__parameters:\n", f.node);
        out += &fact_lines(f, 4);
    }
    // the result must read back with every fact once
    let check: Value = serde_yaml::from_str(&out)
        .map_err(|e| err(source, format!("the expanded file does not parse: {e}")))?;
    for f in &facts {
        let mut set = vec![];
        flatten("", &check[f.node.as_str()]["ros__parameters"], &mut set);
        for (name, _) in &f.params {
            if set.iter().filter(|s| *s == name).count() != 1 {
                return Err(err(
                    source,
                    format!("{}: {name} is not in the expanded file once", f.node),
                ));
            }
        }
    }
    Ok(out)
}

/// The line above each section's team parameters.
const FACTS_COMMENT: &str = "# team facts (from the team description)";

fn fact_lines(f: &NodeFacts, indent: usize) -> String {
    let pad = " ".repeat(indent);
    let mut s = format!("{pad}{FACTS_COMMENT}\n");
    for (name, v) in &f.params {
        let value = crate::role_file::yaml_value(v).unwrap_or_else(|| "[]".into());
        s += &format!("{pad}{name}: {value}\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::team::tests::{team, TEAM};

    #[test]
    fn the_source_keeps_its_comments_and_gets_the_facts_in_its_sections() {
        let src = "# the experiment\nteam: teams/two.yaml\n/**:\n  ros__parameters:\n    mode: lockstep\n\
                   /arm1/arm:\n  ros__parameters:\n    gravity_compensation: true   # kept\n";
        let out = expand(Path::new("e.yaml"), src, &team(), None).unwrap();
        assert!(out.starts_with("# the experiment\n/**:"), "{out}");
        assert!(out.contains("    gravity_compensation: true   # kept\n"));
        assert!(out.contains("/arm1/arm:\n  ros__parameters:\n    # team facts"));
        let v: Value = serde_yaml::from_str(&out).unwrap();
        assert_eq!(
            v["/arm1/arm"]["ros__parameters"]["grasp.rho"][1].as_f64(),
            Some(-0.28)
        );
        assert_eq!(
            v["/arm2/arm"]["ros__parameters"]["tip_link"].as_str(),
            Some("l_ee")
        );
        assert_eq!(
            v["/supervisor"]["ros__parameters"]["team.platforms"][0].as_str(),
            Some("platform1")
        );
    }

    #[test]
    fn a_source_that_sets_a_team_fact_is_refused_naming_it() {
        let src = "team: t.yaml\n/arm1/arm:\n  ros__parameters:\n    grasp:\n      rho: [0.0, 0.0, 0.0]\n";
        let e = expand(Path::new("e.yaml"), src, &team(), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("e.yaml: /arm1/arm sets grasp.rho, a team fact"),
            "{e}"
        );
    }

    #[test]
    fn extends_merges_one_arm_estimate_over_the_base() {
        let dir = std::env::temp_dir().join(format!("coop_team_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("base.yaml"), TEAM).unwrap();
        let src: Value = serde_yaml::from_str(
            "team:\n  extends: base.yaml\n  arms:\n    arm2:\n      grasp:\n        eta: [0.999, 0.0, 0.0, 0.0436]\n",
        )
        .unwrap();
        let t = source_team(&dir.join("e.yaml"), &src).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(t.arms[1].eta, [0.999, 0.0, 0.0, 0.0436]);
        assert_eq!(t.arms[1].rho, [0.0, 0.28, 0.0]);
        assert_eq!(t.arms[0], team().arms[0]);
    }
}
