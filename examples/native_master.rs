//! A native Rust master: loads the built MarsRover FMU with libloading (no FMI library) and
//! runs the thesis's experiment through it, printing the computed peak ratio and periods next
//! to the thesis's numbers.
//!
//! ```text
//! cargo run --release -p fmu_build          # builds target/fmu/MarsRover/
//! cargo run --release --example native_master [FMU_DIR]
//! ```

use fmi_hosts::{host, thesis};

const USAGE: &str = "\
Usage: native_master [FMU_DIR]

Loads the unpacked MarsRover FMU in FMU_DIR (default: target/fmu/MarsRover, written by
`cargo run --release -p fmu_build`) with libloading and runs the thesis's release experiment
through its FMI 2.0 calls, printing the peak ratio and periods next to the thesis's numbers.

Options:
  -h, --help  print this help
";

fn main() {
    if std::env::args().any(|a| a == "-h" || a == "--help") {
        print!("{USAGE}");
        return;
    }
    let dir = std::env::args()
        .nth(1)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(host::default_dir);
    if let Err(e) = thesis::demo(&dir) {
        eprintln!("native_master: {e}");
        std::process::exit(1);
    }
}
