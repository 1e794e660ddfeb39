//! `cargo run -p model-spec --example dense_chain -- BODIES [dense|recursive]`: the spec of a
//! dense spatial chain ([`model_spec::test_models::dense_chain`]) on standard output, for the
//! measurements of docs/performance.md ("Model size", "Recursive forward dynamics").
use model_spec::{DynamicsForm, test_models::dense_chain};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let bodies = args
        .first()
        .and_then(|a| a.parse::<usize>().ok())
        .filter(|&n| n > 0);
    let form = match args.get(1).map(String::as_str) {
        None => Some(DynamicsForm::Dense),
        Some(name) => DynamicsForm::parse(name),
    };
    match (bodies, form) {
        (Some(n), Some(form)) => print!("{}", dense_chain(n, form)),
        _ => {
            eprintln!("usage: dense_chain BODIES [dense|recursive] (BODIES a positive integer)");
            std::process::exit(2);
        }
    }
}
