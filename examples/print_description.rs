//! Prints the generated modelDescription.xml (a quick look without building the FMU).

const USAGE: &str = "\
Usage: print_description [--terrain]

Prints the modelDescription.xml that the variable table generates for MarsRover.fmu (or, with
--terrain, for Terrain.fmu) to stdout, without building the FMU.

Options:
  --terrain   the terrain's description
  -h, --help  print this help
";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        print!("{USAGE}");
        return;
    }
    let xml = match args.first().map(String::as_str) {
        None => mars_rover::description::model_description::<mars_rover::rover::RoverFmu>(),
        Some("--terrain") => {
            mars_rover::description::model_description::<mars_rover::terrain::TerrainFmu>()
        }
        Some(other) => {
            eprintln!("print_description: unknown argument {other}\n\n{USAGE}");
            std::process::exit(2);
        }
    };
    print!("{xml}");
}
