//! `cargo run -p oaca-dynamics --release --example bench -- FILE.urdf [CALLS]`: times RNEA,
//! CRBA and ABA with [`oaca_dynamics::timing`].

use oaca_dynamics::timing::{bench, DEFAULT_CALLS_PER_ROUND, DEFAULT_ROUNDS, DEFAULT_STATES};
use oaca_dynamics::Model;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: bench FILE.urdf [CALLS_PER_ROUND]");
        std::process::exit(2);
    };
    let calls = args
        .next()
        .and_then(|c| c.parse().ok())
        .unwrap_or(DEFAULT_CALLS_PER_ROUND);
    let model = match Model::from_urdf_file(&path) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    let report = bench(&model, calls, DEFAULT_ROUNDS, DEFAULT_STATES);
    println!("{} (nv = {}): {report}", model.name(), model.nv());
}
