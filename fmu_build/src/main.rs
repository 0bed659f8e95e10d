//! Builds MarsRover.fmu and Terrain.fmu: compiles each FMU's shared library in release mode, writes
//! modelDescription.xml and documentation/index.html from the variable table (and the checked-in
//! copies: modelDescription/, with the FMI 3.0 descriptions in modelDescription/fmi3/, and
//! docs/variables.md), checks that the library accepts the description's GUID, and zips the
//! archive deterministically (the same sources give the same bytes).
//!
//! The libraries are linked by zig against glibc 2.17 (target `x86_64-unknown-linux-gnu.2.17`,
//! through cargo-zigbuild), so they load on every x86_64 Linux with glibc 2.17 or later. Both
//! tools are pinned and installed on first use into a cache directory (see [`tools`]).
//!
//! The FMUs' modelDescription.xml carry `generationDateAndTime`: the commit time, from
//! SOURCE_DATE_EPOCH when set, else the time of git's HEAD commit, else none. The checked-in copies
//! under modelDescription/ are the same descriptions without that attribute (so they stay
//! current across commits).
//!
//! ```text
//! cargo run --release -p fmu_build              # build target/fmu/MarsRover.fmu
//! cargo run --release -p fmu_build -- --demo    # ... and run the thesis experiment through it
//! cargo run --release -p fmu_build -- --check   # fail if modelDescription/ (FMI 2.0 and fmi3/) or docs/variables.md is stale
//! cargo run --release -p fmu_build -- --dependencies  # print the dependency tables the builds embed, as shell exports
//! ```

mod tools;

use fmi_hosts::{host, host3, thesis};
use mars_rover::description;
use mars_rover::fmi2::Model;
use mars_rover::fmu::rover::RoverFmu;
use mars_rover::fmu::terrain::TerrainFmu;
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
    let rover3_xml = root.join("modelDescription/fmi3/modelDescription.xml");
    let terrain3_xml = root.join("modelDescription/fmi3/Terrain/modelDescription.xml");
    let variables_md = root.join("docs/variables.md");
    // The FMI 3.0 descriptions (checked in, undated), from the same tables.
    let fmi3_xml = [
        (
            root.join("modelDescription/fmi3/modelDescription.xml"),
            description::fmi3::model_description::<RoverFmu> as fn() -> String,
        ),
        (
            root.join("modelDescription/fmi3/Terrain/modelDescription.xml"),
            description::fmi3::model_description::<TerrainFmu>,
        ),
    ];
    // The dependency tables every library build embeds, for the builds fmu_build does not make
    // (fuzzing, sanitizers: tests/run_all.sh), which would otherwise measure them when first
    // asked. Shell exports; the tables hold only digits and ".,:;".
    if args.iter().any(|a| a == "--dependencies") {
        println!(
            "export MARSROVER_DEPENDENCIES='{}'",
            description::dependencies::encode::<RoverFmu>()
        );
        println!(
            "export TERRAIN_DEPENDENCIES='{}'",
            description::dependencies::encode::<TerrainFmu>()
        );
        return Ok(());
    }
    if args.iter().any(|a| a == "--check") {
        check(&rover_xml, &description::model_description::<RoverFmu>())?;
        check(
            &terrain_xml,
            &description::model_description::<TerrainFmu>(),
        )?;
        for (path, xml) in &fmi3_xml {
            check(path, &xml())?;
        }
        return check(&variables_md, &mars_rover::fmu::variables_markdown());
    }
    let cargo = !args.iter().any(|a| a == "--no-cargo");
    let zigbuild = if cargo { Some(tools::install()?) } else { None };
    let epoch = source_date_epoch(&root)?;
    // The exported model and the FMI version are features of the one crate: four builds of
    // it (the dependencies are built once).
    // Every build of a model gets all of its identities (GUID, instantiation token) and its
    // dependency table, so that no library carries the code that computes them.
    let rover_deps = description::dependencies::encode::<RoverFmu>();
    let rover_env = [
        ("MARSROVER_GUID", RoverFmu::guid()),
        ("MARSROVER_TOKEN", RoverFmu::instantiation_token()),
        ("MARSROVER_DEPENDENCIES", &rover_deps),
    ];
    let terrain_deps = description::dependencies::encode::<TerrainFmu>();
    let terrain_env = [
        ("TERRAIN_GUID", TerrainFmu::guid()),
        ("TERRAIN_TOKEN", TerrainFmu::instantiation_token()),
        ("TERRAIN_DEPENDENCIES", &terrain_deps),
    ];
    let zb = zigbuild.as_ref();
    let rover_lib = build_library(&root, &target, zb, None, &rover_env)?;
    let terrain_lib = build_library(&root, &target, zb, Some("terrain-fmu"), &terrain_env)?;
    let rover3_lib = build_library(&root, &target, zb, Some("fmi3"), &rover_env)?;
    let terrain3_lib = build_library(&root, &target, zb, Some("terrain-fmu,fmi3"), &terrain_env)?;
    let rover_dir = package::<RoverFmu>(&target, &rover_lib, &rover_xml, epoch, Version::Fmi2)?;
    package::<TerrainFmu>(&target, &terrain_lib, &terrain_xml, epoch, Version::Fmi2)?;
    package::<RoverFmu>(&target, &rover3_lib, &rover3_xml, epoch, Version::Fmi3)?;
    package::<TerrainFmu>(&target, &terrain3_lib, &terrain3_xml, epoch, Version::Fmi3)?;
    write(
        &variables_md,
        mars_rover::fmu::variables_markdown().as_bytes(),
    )?;
    println!("wrote {}", variables_md.display());
    for (path, xml) in &fmi3_xml {
        write(path, xml().as_bytes())?;
        println!("wrote {}", path.display());
    }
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

/// The time the FMU is dated with: SOURCE_DATE_EPOCH (seconds since 1970) when set, else the
/// committer time of git's HEAD, else none (not a git checkout: the attribute is left out).
fn source_date_epoch(root: &Path) -> Result<Option<i64>, String> {
    if let Ok(v) = std::env::var("SOURCE_DATE_EPOCH") {
        return v.trim().parse().map(Some).map_err(|_| {
            format!("SOURCE_DATE_EPOCH = {v:?} is not a whole number of seconds since 1970")
        });
    }
    let out = Command::new("git")
        .args(["log", "-1", "--format=%ct"])
        .current_dir(root)
        .output();
    Ok(match out {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).trim().parse().ok(),
        _ => None,
    })
}

/// The triple the libraries are built for: x86_64 Linux, glibc 2.17 symbol versions at most.
const TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

/// Builds a model's library with cargo-zigbuild (None: reuse the last build); its GUID (computed
/// here from the description) is embedded at compile time, so the library needs no description
/// generator of its own.
fn build_library(
    root: &Path,
    target: &Path,
    zigbuild: Option<&tools::ZigBuild>,
    features: Option<&str>,
    env: &[(&str, &str)],
) -> Result<PathBuf, String> {
    if let Some(zb) = zigbuild {
        let mut cmd = zb.command();
        // `rustc --crate-type cdylib`: the library compiled as the shared library alone. Built
        // together with the crate's rlib (both of Cargo.toml's crate types), every public item
        // stays in the object for the rlib; the linker drops the dead code, but LLD keeps the
        // exception tables (.gcc_except_table) of every function, about a third of the
        // library's.
        cmd.args(["rustc", "--release", "--lib", "-p", "mars_rover"])
            .args(["--crate-type", "cdylib"])
            .args(["--target", TARGET])
            .current_dir(root)
            .env("CARGO_TARGET_DIR", target)
            .envs(env.iter().copied());
        // single-version: each library serves the one FMI version it exports.
        let all = match features {
            Some(f) => format!("single-version,{f}"),
            None => "single-version".to_string(),
        };
        cmd.args(["--features", &all]);
        let status = cmd
            .status()
            .map_err(|e| format!("cannot run cargo-zigbuild: {e}"))?;
        if !status.success() {
            return Err(format!(
                "cargo zigbuild of the library ({}) failed",
                features.unwrap_or("rover")
            ));
        }
    }
    // cargo names the output directory after the triple without its glibc suffix. Every
    // flavour is built in the one target directory (the dependencies once), so each library is
    // copied out before the next build overwrites it.
    let built = target.join("x86_64-unknown-linux-gnu/release/libmars_rover.so");
    let kept = target.join(format!(
        "x86_64-unknown-linux-gnu/release/libmars_rover-{}.so",
        features.unwrap_or("rover").replace(',', "-")
    ));
    if zigbuild.is_some() {
        std::fs::copy(&built, &kept).map_err(|e| format!("{}: {e}", built.display()))?;
    }
    Ok(kept)
}

/// The FMI version of an archive.
#[derive(Clone, Copy, PartialEq)]
enum Version {
    Fmi2,
    Fmi3,
}

/// Writes the checked-in description (undated), the unpacked FMU and the archive of model M in
/// FMI version `v` (its description dated `epoch`); checks that the library accepts the
/// description's GUID or instantiation token.
fn package<M: Model>(
    target: &Path,
    lib: &Path,
    checked_in: &Path,
    epoch: Option<i64>,
    v: Version,
) -> Result<PathBuf, String> {
    let id = M::info().model_name;
    let (plain, xml, name, platform) = match v {
        Version::Fmi2 => (
            description::model_description::<M>(),
            description::model_description_dated::<M>(epoch),
            id.to_string(),
            "linux64",
        ),
        Version::Fmi3 => (
            description::fmi3::model_description::<M>(),
            description::fmi3::model_description_dated::<M>(epoch),
            format!("{id}-fmi3"),
            "x86_64-linux",
        ),
    };
    write(checked_in, plain.as_bytes())?;
    let so = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    let doc = description::documentation_html::<M>();
    let dir = target.join("fmu").join(&name);
    let so_name = format!("binaries/{platform}/{id}.so");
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
    match v {
        Version::Fmi2 => {
            let fmu = host::Fmu::load(&dir)?;
            fmu.instantiate("fmu_build", false).map_err(|log| {
                format!(
                    "the built {id} library refuses the description's GUID: {:?}",
                    log.lock().unwrap()
                )
            })?;
        }
        Version::Fmi3 => {
            let fmu = host3::Fmu3::load(&dir)?;
            fmu.cs("fmu_build", false, false).map_err(|log| {
                format!(
                    "the built {id} FMI 3.0 library refuses the description's instantiationToken: {:?}",
                    log.lock().unwrap()
                )
            })?;
        }
    }
    let archive = target.join("fmu").join(format!("{name}.fmu"));
    let bytes = zip_files(&files)?;
    write(&archive, &bytes)?;
    println!(
        "wrote {} ({} variables, {} {})",
        checked_in.display(),
        M::variables().len(),
        match v {
            Version::Fmi2 => "GUID",
            Version::Fmi3 => "instantiationToken",
        },
        match v {
            Version::Fmi2 => M::guid(),
            Version::Fmi3 => M::instantiation_token(),
        }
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

/// Zopfli's iterations per deflate block: the zip crate's levels above 9 are 9 + iterations.
const ZOPFLI_ITERATIONS: i64 = 15;

/// A deterministic zip: fixed order, fixed timestamps and permissions, forward slashes; deflate
/// by zopfli (its output is a function of the input and the iteration count alone).
fn zip_files(files: &[(&str, &[u8])]) -> Result<Vec<u8>, String> {
    use zip::write::SimpleFileOptions;
    let mut buf = std::io::Cursor::new(Vec::new());
    let mut z = zip::ZipWriter::new(&mut buf);
    let opts = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .compression_level(Some(9 + ZOPFLI_ITERATIONS))
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    for (name, data) in files {
        z.start_file(*name, opts).map_err(|e| e.to_string())?;
        z.write_all(data).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(buf.into_inner())
}
