//! The Foxglove / Lichtblick layouts under `layouts/` (issue 18) name only what the team publishes: every
//! topic a panel reads is in the topic graph (`coop_graph::topics::TOPICS`, its `{arm}`, `{platform}`
//! and `{robot}` templates matching the paper team's names), and every message path walks fields that
//! exist in that topic's type (`coop_msgs`'s field lists; array indices only on arrays; a plotted path
//! ends at a number). Checked against our definitions, not by opening the layout in the app.

use std::path::PathBuf;

fn layouts() -> Vec<PathBuf> {
    let dir = crate::common::workspace_root().join("layouts");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    v.sort();
    v
}

/// One segment of a topic name against one of a template (`{arm}` matches `arm1`, ...).
fn segment_matches(template: &str, name: &str) -> bool {
    let numbered = |prefix: &str| {
        name.strip_prefix(prefix)
            .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
    };
    match template {
        "{arm}" => numbered("arm"),
        "{platform}" => numbered("platform"),
        "{robot}" => numbered("robot"),
        t => t == name,
    }
}

/// The type of `topic` in the topic graph.
fn topic_type(topic: &str) -> Option<&'static str> {
    coop_graph::topics::TOPICS
        .iter()
        .find(|t| {
            let a: Vec<&str> = t.name.split('/').collect();
            let b: Vec<&str> = topic.split('/').collect();
            a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| segment_matches(x, y))
        })
        .map(|t| t.type_name)
}

const NUMBERS: [&str; 11] = [
    "bool", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "float32",
    "float64",
];

/// Walks `path` (`/topic.field[i].field...`): the type it ends at, or what is wrong.
fn walk(path: &str) -> Result<String, String> {
    let (topic, fields) = path.split_once('.').unwrap_or((path, ""));
    let mut ty = topic_type(topic)
        .ok_or_else(|| format!("{topic} is not a topic of the graph"))?
        .to_string();
    for seg in fields.split('.').filter(|s| !s.is_empty()) {
        let (name, indexed) = match seg.split_once('[') {
            Some((n, rest)) if rest.ends_with(']') => (n, true),
            Some(_) => return Err(format!("{path}: bad index in '{seg}'")),
            None => (seg, false),
        };
        let info =
            coop_msgs::find_type(&ty).ok_or_else(|| format!("{path}: '{ty}' has no fields"))?;
        let field_ty = (info.fields)()
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| *t)
            .ok_or_else(|| format!("{path}: {ty} has no field '{name}'"))?;
        ty = match (indexed, field_ty.find('[')) {
            (true, Some(i)) => field_ty[..i].to_string(),
            (true, None) => return Err(format!("{path}: '{name}' ({field_ty}) is not an array")),
            (false, _) => field_ty.to_string(),
        };
    }
    Ok(ty)
}

#[test]
fn the_path_walk_finds_fields_and_refuses_what_is_not_there() {
    assert_eq!(
        walk("/object/internal_wrench.arms[3].internal.force.x").as_deref(),
        Ok("float64")
    );
    assert_eq!(
        walk("/arm2/wrench.wrench.torque.z").as_deref(),
        Ok("float64")
    );
    assert_eq!(
        walk("/object/internal_wrench.arms").as_deref(),
        Ok("coop_msgs/InternalWrench[]")
    );
    assert!(walk("/object/internal_wrench.arms.internal").is_err()); // a field of an array: index it
    assert!(walk("/object/internal_wrench.arm[0]")
        .unwrap_err()
        .contains("no field 'arm'"));
    assert!(walk("/object/pose.pose[0]")
        .unwrap_err()
        .contains("not an array"));
    assert!(walk("/arm/wrench.wrench")
        .unwrap_err()
        .contains("not a topic"));
}

#[test]
fn every_layout_names_topics_and_fields_the_team_publishes() {
    let files = layouts();
    assert!(!files.is_empty(), "no layout under layouts/");
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text)
            .unwrap_or_else(|e| panic!("{}: not JSON: {e}", f.display()));
        let panels = v["configById"]
            .as_object()
            .unwrap_or_else(|| panic!("{}: no configById", f.display()));
        let mut bad = vec![];
        let mut checked = 0;
        for (id, cfg) in panels {
            let kind = id.split('!').next().unwrap_or("");
            let mut paths: Vec<(String, bool)> = vec![]; // (path, must end at a number)
            for p in cfg["paths"].as_array().into_iter().flatten() {
                paths.push((p["value"].as_str().unwrap_or("").to_string(), true));
            }
            if let Some(t) = cfg["topicPath"].as_str() {
                paths.push((t.to_string(), false));
            }
            for t in cfg["topics"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(k, _)| k)
            {
                paths.push((t.clone(), false));
            }
            for l in cfg["layers"]
                .as_object()
                .into_iter()
                .flatten()
                .map(|(_, l)| l)
            {
                if let Some(t) = l["topic"].as_str() {
                    paths.push((t.to_string(), false));
                }
            }
            for (p, number) in paths {
                checked += 1;
                match walk(&p) {
                    Ok(ty) if number && !NUMBERS.contains(&ty.as_str()) => {
                        bad.push(format!("{kind} {id}: {p} ends at {ty}, not a number"))
                    }
                    Ok(_) => {}
                    Err(e) => bad.push(format!("{kind} {id}: {e}")),
                }
            }
        }
        assert!(bad.is_empty(), "{}: {bad:#?}", f.display());
        assert!(checked > 0, "{}: no topic in any panel", f.display());
    }
}
