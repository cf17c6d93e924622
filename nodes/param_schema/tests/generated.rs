//! Every file the node schemas generate is what its schema gives: the nodes' typed parameter modules,
//! the role-default files and the README's parameter tables (`cargo run -p coop_param_schema -- --write`).

use std::path::Path;

#[test]
fn generated_files_match_their_schemas() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let generated = coop_param_schema::generate(&root).unwrap();
    let stale = coop_param_schema::stale(&root, &generated);
    assert!(
        stale.is_empty(),
        "not what the schemas give (run `cargo run -p coop_param_schema -- --write`): {stale:?}"
    );
}
