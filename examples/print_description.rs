//! Prints the generated modelDescription.xml (a quick look without building the FMU).

const USAGE: &str = "\
Usage: print_description [--terrain] [--fmi3]

Prints the modelDescription.xml that the variable table generates for MarsRover.fmu (or, with
--terrain, for Terrain.fmu) to stdout, without building the FMU.

Options:
  --terrain   the terrain's description
  --fmi3      the FMI 3.0 description (MarsRover-fmi3.fmu, Terrain-fmi3.fmu)
  -h, --help  print this help
";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        print!("{USAGE}");
        return;
    }
    use mars_rover::description::{fmi3, model_description};
    use mars_rover::fmu::{rover::RoverFmu, terrain::TerrainFmu};
    let (mut terrain, mut v3) = (false, false);
    for a in &args {
        match a.as_str() {
            "--terrain" => terrain = true,
            "--fmi3" => v3 = true,
            other => {
                eprintln!("print_description: unknown argument {other}\n\n{USAGE}");
                std::process::exit(2);
            }
        }
    }
    let xml = match (terrain, v3) {
        (false, false) => model_description::<RoverFmu>(),
        (true, false) => model_description::<TerrainFmu>(),
        (false, true) => fmi3::model_description::<RoverFmu>(),
        (true, true) => fmi3::model_description::<TerrainFmu>(),
    };
    print!("{xml}");
}
