//! Builds MarsRover.fmu and Terrain.fmu: compiles each FMU's shared library in release mode, writes
//! modelDescription.xml and documentation/index.html from the variable table (and the checked-in
//! copies: modelDescription/ and docs/variables.md), checks that the
//! library accepts the description's GUID, and zips the archive deterministically (the same
//! sources give the same bytes).
//!
//! ```text
//! cargo run --release -p fmu_build              # build target/fmu/MarsRover.fmu
//! cargo run --release -p fmu_build -- --demo    # ... and run the thesis experiment through it
//! cargo run --release -p fmu_build -- --check   # fail if modelDescription/ or docs/variables.md is stale
//! ```

#[path = "../../tests/common/host.rs"]
mod host;
#[path = "../../tests/common/thesis.rs"]
mod thesis;

use mars_rover::description;
use mars_rover::fmi2::Model;
use mars_rover::rover::RoverFmu;
use mars_rover::terrain::TerrainFmu;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    if let Err(e) = run() {
        eprintln!("fmu_build: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("no workspace root")?
        .to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let rover_xml = root.join("modelDescription/modelDescription.xml");
    let terrain_xml = root.join("modelDescription/Terrain/modelDescription.xml");
    let variables_md = root.join("docs/variables.md");
    if args.iter().any(|a| a == "--check") {
        check(&rover_xml, &description::model_description::<RoverFmu>())?;
        check(
            &terrain_xml,
            &description::model_description::<TerrainFmu>(),
        )?;
        return check(&variables_md, &description::variables_markdown());
    }
    let cargo = !args.iter().any(|a| a == "--no-cargo");
    // Each model's library is built in a target directory of its own (the exported model is a
    // feature of the one crate).
    let rover_lib = build_library(
        &root,
        &target,
        cargo,
        None,
        ("MARSROVER_GUID", RoverFmu::guid()),
    )?;
    let terrain_target = target.join("terrain");
    let terrain_lib = build_library(
        &root,
        &terrain_target,
        cargo,
        Some("terrain-fmu"),
        ("TERRAIN_GUID", TerrainFmu::guid()),
    )?;
    let rover_dir = package::<RoverFmu>(&target, &rover_lib, &rover_xml)?;
    package::<TerrainFmu>(&target, &terrain_lib, &terrain_xml)?;
    write(&variables_md, description::variables_markdown().as_bytes())?;
    println!("wrote {}", variables_md.display());
    if args.iter().any(|a| a == "--demo") {
        thesis::demo(&rover_dir)?;
    }
    Ok(())
}

fn check(checked_in: &Path, generated: &str) -> Result<(), String> {
    let current = std::fs::read_to_string(checked_in).unwrap_or_default();
    if current != generated {
        return Err(format!(
            "{} is not current: run `cargo run --release -p fmu_build`",
            checked_in.display()
        ));
    }
    println!("{} is current", checked_in.display());
    Ok(())
}

/// Builds a model's library; its GUID (computed here from the description) is embedded at
/// compile time, so the library needs no description generator of its own.
fn build_library(
    root: &Path,
    target: &Path,
    cargo: bool,
    feature: Option<&str>,
    guid: (&str, &str),
) -> Result<PathBuf, String> {
    if cargo {
        let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
        cmd.args(["build", "--release", "--lib", "-p", "mars_rover"])
            .current_dir(root)
            .env("CARGO_TARGET_DIR", target)
            .env(guid.0, guid.1);
        if let Some(f) = feature {
            cmd.args(["--features", f]);
        }
        let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
        if !status.success() {
            return Err(format!(
                "cargo build of the library ({}) failed",
                feature.unwrap_or("rover")
            ));
        }
    }
    Ok(target.join("release/libmars_rover.so"))
}

/// Writes the checked-in description, the unpacked FMU and the archive of model M; checks that
/// the library accepts the description's GUID.
fn package<M: Model>(target: &Path, lib: &Path, checked_in: &Path) -> Result<PathBuf, String> {
    let id = M::info().model_name;
    let xml = description::model_description::<M>();
    let so = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let doc = description::documentation_html::<M>();
    write(checked_in, xml.as_bytes())?;
    let dir = target.join("fmu").join(id);
    let so_name = format!("binaries/linux64/{id}.so");
    let files: [(&str, &[u8]); 3] = [
        ("modelDescription.xml", xml.as_bytes()),
        (&so_name, &so),
        ("documentation/index.html", doc.as_bytes()),
    ];
    if dir.exists() {
        std::fs::remove_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    for (name, data) in files {
        write(&dir.join(name), data)?;
    }
    let fmu = host::Fmu::load(&dir)?;
    fmu.instantiate("fmu_build", false).map_err(|log| {
        format!(
            "the built {id} library refuses the description's GUID: {:?}",
            log.lock().unwrap()
        )
    })?;
    drop(fmu);
    let archive = target.join("fmu").join(format!("{id}.fmu"));
    let bytes = zip_files(&files)?;
    write(&archive, &bytes)?;
    println!(
        "wrote {} ({} variables, GUID {})",
        checked_in.display(),
        M::variables().len(),
        M::guid()
    );
    println!(
        "wrote {}/ (modelDescription.xml, {so_name}, documentation/index.html)",
        dir.display()
    );
    println!("wrote {} ({} bytes)", archive.display(), bytes.len());
    Ok(dir)
}

fn write(path: &Path, data: &[u8]) -> Result<(), String> {
    if let Some(p) = path.parent() {
        std::fs::create_dir_all(p).map_err(|e| format!("{}: {e}", p.display()))?;
    }
    std::fs::write(path, data).map_err(|e| format!("{}: {e}", path.display()))
}

/// A deterministic zip: fixed order, fixed timestamps and permissions, deflate, forward slashes.
fn zip_files(files: &[(&str, &[u8])]) -> Result<Vec<u8>, String> {
    use zip::write::SimpleFileOptions;
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(9))
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, data) in files {
        z.start_file(*name, opts).map_err(|e| e.to_string())?;
        z.write_all(data).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(buf.into_inner())
}
