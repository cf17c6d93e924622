//! The robot descriptions render: every link of every URDF in `urdf/` has visual geometry (RViz, Foxglove
//! and Lichtblick draw `/robotK/robot_description` from it) with a positive size, and every visual has a
//! colour. Read with urdf-rs, as the suite reads them.

use std::path::PathBuf;

fn descriptions() -> Vec<PathBuf> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "{files:?}");
    files
}

fn positive(g: &urdf_rs::Geometry) -> bool {
    match g {
        urdf_rs::Geometry::Box { size } => size.iter().all(|s| *s > 0.0),
        urdf_rs::Geometry::Cylinder { radius, length } => *radius > 0.0 && *length > 0.0,
        urdf_rs::Geometry::Sphere { radius } => *radius > 0.0,
        _ => true,
    }
}

#[test]
fn every_link_of_every_description_has_a_visual() {
    for f in descriptions() {
        let robot = urdf_rs::read_file(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        for link in &robot.links {
            assert!(
                !link.visual.is_empty(),
                "{}: link {} has no <visual>",
                f.display(),
                link.name
            );
            for v in &link.visual {
                assert!(
                    positive(&v.geometry),
                    "{}: {}: {:?}",
                    f.display(),
                    link.name,
                    v.geometry
                );
                assert!(
                    v.material.as_ref().is_some_and(|m| m.color.is_some()),
                    "{}: {}: a visual without a colour",
                    f.display(),
                    link.name
                );
            }
        }
    }
}
