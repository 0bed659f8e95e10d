//! The pinned linker toolchain: zig (the `ziglang` package from PyPI, in a virtual environment of
//! its own) and cargo-zigbuild (from crates.io, `cargo install --locked`), which links the FMU
//! libraries against glibc 2.17's symbol versions.
//!
//! Both are installed on first use into one directory per pair of versions:
//! `$MARS_ROVER_TOOLS_DIR`, else `$XDG_CACHE_HOME/mars-rover`, else `~/.cache/mars-rover`
//! (outside the repository, so `cargo clean` keeps them). Once installed, finding them costs two
//! file lookups and no process.

use std::path::{Path, PathBuf};
use std::process::Command;

/// cargo-zigbuild's version (crates.io).
pub const CARGO_ZIGBUILD: &str = "0.25.0";
/// zig's version (the `ziglang` wheel on PyPI).
pub const ZIGLANG: &str = "0.17.1";

/// An installed cargo-zigbuild with the zig it is to use.
pub struct ZigBuild {
    exe: PathBuf,
    python: PathBuf,
    // The system's unwinder, linked as a shared library (None: zig's static libunwind).
    gcc_s: Option<PathBuf>,
}

impl ZigBuild {
    /// `cargo-zigbuild`, told to run zig as `<venv python> -m ziglang`, with the flags of
    /// [`rustflags`] added to whatever rustflags the environment has.
    pub fn command(&self) -> Command {
        let mut cmd = Command::new(&self.exe);
        cmd.env("CARGO_ZIGBUILD_PYTHON_PATH", &self.python);
        let mut flags: Vec<String> = match std::env::var("CARGO_ENCODED_RUSTFLAGS") {
            Ok(f) if !f.is_empty() => f.split('\x1f').map(String::from).collect(),
            _ => std::env::var("RUSTFLAGS")
                .unwrap_or_default()
                .split_whitespace()
                .map(String::from)
                .collect(),
        };
        flags.extend(rustflags(self.gcc_s.as_deref()));
        cmd.env_remove("RUSTFLAGS")
            .env("CARGO_ENCODED_RUSTFLAGS", flags.join("\x1f"));
        cmd
    }
}

/// The libraries' extra rustflags.
/// - Rust's std unwinds through libgcc_s, which cargo-zigbuild replaces by zig's static
///   libunwind (about 13 KB of the compressed library); given the system's libgcc_s.so.1, the
///   libraries link to it instead, as natively built Rust libraries do (its `_Unwind_*`
///   symbols carry versions from GCC 3.0 to 4.2.0).
/// - One symbol hash table (the GNU one, which every glibc since 2.5 reads), not two.
/// - LLVM's inline threshold 25 for functions without an inline hint (opt-level 3 has 250):
///   about 10 KB less compressed library. What the step runs is marked `#[inline]` (nalgebra's
///   small functions, the model's, the boundary's array checks) and keeps the hinted threshold:
///   examples/bench counts the same instructions per step at 25 as at 250, fewer for the
///   master's cycle, more for an FMU state's serialization (BENCHMARKS.md).
/// - The dependencies' source paths (in panic locations) without the cargo home they were
///   built from, so that the bytes do not depend on where the registry is.
fn rustflags(gcc_s: Option<&Path>) -> Vec<String> {
    let mut flags = vec![
        "-Clink-arg=-Wl,--hash-style=gnu".to_string(),
        "-Cllvm-args=-inline-threshold=25".to_string(),
    ];
    if let Some(p) = gcc_s {
        flags.push(format!("-Clink-arg={}", p.display()));
    }
    let home = std::env::var_os("CARGO_HOME")
        .filter(|h| !h.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cargo")));
    if let Some(home) = home {
        let canonical = home.canonicalize().ok().filter(|c| *c != home);
        for h in std::iter::once(home).chain(canonical) {
            flags.push(format!("--remap-path-prefix={}=/cargo", h.display()));
        }
    }
    flags
}

/// The system's libgcc_s.so.1: where the C compiler that links Rust programs finds it, else in
/// the usual library directories. Every machine that runs rustc has it (rustc links to it).
fn find_gcc_s() -> Option<PathBuf> {
    let cc = std::env::var_os("CC").unwrap_or_else(|| "cc".into());
    let asked = Command::new(cc)
        .arg("-print-file-name=libgcc_s.so.1")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()));
    let usual = [
        "/lib/x86_64-linux-gnu",
        "/usr/lib/x86_64-linux-gnu",
        "/lib64",
        "/usr/lib64",
        "/usr/lib",
        "/lib",
    ]
    .map(|d| Path::new(d).join("libgcc_s.so.1"));
    asked
        .into_iter()
        .chain(usual)
        .find(|p| p.is_absolute() && p.is_file())
}

fn base_dir() -> Result<PathBuf, String> {
    let var = |k: &str| {
        std::env::var_os(k)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(d) = var("MARS_ROVER_TOOLS_DIR") {
        return Ok(d);
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        return Ok(d.join("mars-rover"));
    }
    var("HOME")
        .map(|h| h.join(".cache/mars-rover"))
        .ok_or_else(|| {
            "neither MARS_ROVER_TOOLS_DIR nor HOME is set: no place for the tools".into()
        })
}

/// Finds the pinned tools, installing what is missing.
pub fn install() -> Result<ZigBuild, String> {
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        return Err("the FMU libraries are built on x86_64 Linux only".into());
    }
    let dir = base_dir()?.join(format!("tools-zigbuild{CARGO_ZIGBUILD}-zig{ZIGLANG}"));
    let python = install_ziglang(&dir.join("venv"))?;
    let exe = install_cargo_zigbuild(&dir.join("cargo"))?;
    let gcc_s = find_gcc_s();
    if gcc_s.is_none() {
        eprintln!("fmu_build: no libgcc_s.so.1 found: the libraries carry zig's static libunwind");
    }
    Ok(ZigBuild { exe, python, gcc_s })
}

fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("{what}: cannot start {:?}: {e}", cmd.get_program()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

/// A virtual environment with ziglang==ZIGLANG; the stamp file is written once zig answers.
fn install_ziglang(venv: &Path) -> Result<PathBuf, String> {
    let python = venv.join("bin/python");
    let stamp = venv.join(format!("ziglang-{ZIGLANG}.installed"));
    if stamp.is_file() && python.is_file() {
        return Ok(python);
    }
    eprintln!(
        "fmu_build: installing zig (ziglang=={ZIGLANG} from PyPI) into {}",
        venv.display()
    );
    if !python.is_file() {
        let host = std::env::var_os("PYTHON").unwrap_or_else(|| "python3".into());
        run(
            Command::new(host).arg("-m").arg("venv").arg(venv),
            "python3 -m venv",
        )?;
    }
    run(
        Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
            ])
            .arg(format!("ziglang=={ZIGLANG}")),
        "pip install ziglang",
    )?;
    let out = Command::new(&python)
        .args(["-m", "ziglang", "version"])
        .output()
        .map_err(|e| format!("python -m ziglang version: {e}"))?;
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    if version != ZIGLANG {
        return Err(format!("zig reports version {version:?}, not {ZIGLANG}"));
    }
    std::fs::write(&stamp, "").map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(python)
}

/// cargo-zigbuild CARGO_ZIGBUILD with its locked dependencies, installed under `root`.
fn install_cargo_zigbuild(root: &Path) -> Result<PathBuf, String> {
    let exe = root.join("bin/cargo-zigbuild");
    if exe.is_file() {
        return Ok(exe);
    }
    eprintln!(
        "fmu_build: installing cargo-zigbuild {CARGO_ZIGBUILD} from crates.io into {}",
        root.display()
    );
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    run(
        Command::new(cargo)
            .args([
                "install",
                "--locked",
                "--quiet",
                "--version",
                CARGO_ZIGBUILD,
            ])
            .arg("--root")
            .arg(root)
            .arg("cargo-zigbuild")
            // its own temporary target directory, not the project's
            .env_remove("CARGO_TARGET_DIR"),
        "cargo install cargo-zigbuild",
    )?;
    Ok(exe)
}
