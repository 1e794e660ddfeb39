//! `cargo run -p model-spec --example check FILE...`: validate spec files, print diagnostics.
fn main() {
    let mut failed = false;
    for arg in std::env::args().skip(1) {
        match model_spec::load(std::path::Path::new(&arg)) {
            Ok(m) => println!(
                "{arg}: ok: {} bodies, {} coordinates ({} free), {} parameters, {} sensors, {} forces, {} constraints",
                m.bodies.len(),
                m.coordinates.len(),
                m.free_coordinates().len(),
                m.parameters.len(),
                m.sensors.len(),
                m.forces.len(),
                m.constraints.len()
            ),
            Err(d) => {
                failed = true;
                eprintln!("{d}");
            }
        }
    }
    std::process::exit(i32::from(failed));
}
