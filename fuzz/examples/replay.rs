//! Replays one input of a fuzz target, given as hex or as a file, with the scenario printed:
//!     ARMKIT_FUZZ_TRACE=1 cargo run -p armkit-fuzz --example replay -- control 4a9f32...
//!     cargo run -p armkit-fuzz --example replay -- sim fuzz/artifacts/sim/crash-...

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (target, input) = match args.as_slice() {
        [_, t, i] => (t.as_str(), i.as_str()),
        _ => {
            eprintln!("usage: replay TARGET HEX|FILE");
            std::process::exit(2);
        }
    };
    let bytes = match std::fs::read(input) {
        Ok(b) => b,
        Err(_) => {
            (0..input.len() / 2).map(|i| u8::from_str_radix(&input[2 * i..2 * i + 2], 16).expect("hex")).collect()
        }
    };
    match target {
        "sim" => armkit_fuzz::sim::run(&bytes),
        "control" => armkit_fuzz::control::run(&bytes),
        "urdf" => armkit_fuzz::urdf::run(&bytes),
        _ => panic!("unknown target {target}"),
    }
    println!("{target}: no panic");
}
