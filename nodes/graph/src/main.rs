//! `coop-graph topics`: prints the topic table the README holds.
fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("topics") => print!("{}", coop_graph::topics::topic_table()),
        _ => {
            eprintln!("usage: coop-graph topics");
            std::process::exit(2);
        }
    }
}
