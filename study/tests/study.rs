//! The runner on the project's FMUs (Terrain.fmu -> MarsRover.fmu, system/OspSystemStructure.xml):
//! runs that do not depend on the number of threads nor on instance reuse, metrics that agree
//! with the series they fold, refused and timed-out runs reported while the others go on, and
//! every kind of bad input refused before any run with the file and line it came from.
//!
//! The FMUs: $MARS_ROVER_FMU and $MARS_ROVER_TERRAIN_FMU, else target/fmu/MarsRover.fmu and
//! target/fmu/Terrain.fmu of the workspace (`cargo run --release -p fmu_build`).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use fmi_study::{Control, Plan, Runs, Status, Study};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn fmu(var: &str, name: &str) -> PathBuf {
    let p = std::env::var_os(var)
        .map(PathBuf::from)
        .unwrap_or_else(|| repo().join("target/fmu").join(name));
    assert!(
        p.exists(),
        "{} is missing: build the FMUs (cargo run --release -p fmu_build) or set {var}",
        p.display()
    );
    p
}

fn rover() -> PathBuf {
    fmu("MARS_ROVER_FMU", "MarsRover.fmu")
}

fn terrain() -> PathBuf {
    fmu("MARS_ROVER_TERRAIN_FMU", "Terrain.fmu")
}

/// A scratch directory of its own for each test.
fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "fmi_study_test-{}-{}-{name}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The bump study: the OSP system with the FMUs of this build, Mars gravity (from the
/// system), unilateral contact, full coupling, `stop` seconds at 1 ms, and `extra` TOML.
fn bump_study(dir: &Path, stop: f64, extra: &str) -> PathBuf {
    let text = format!(
        r#"system = "{system}"
stop_time = {stop:?}

[[fmu]]
name = "terrain"
path = "{terrain}"

[[fmu]]
name = "rover"
path = "{rover}"

[start]
"rover.contact" = 2
"rover.coupling" = 2

[[metric]]
name = "peak_acc"
variable = "rover.y_ddot"
kind = "max_abs"

[[metric]]
name = "least_load"
variable = "rover.N_fl"
kind = "min"

[[metric]]
name = "most_pitch"
variable = "rover.theta_z"
kind = "max"

[[metric]]
name = "rms_y"
variable = "rover.y"
kind = "rms"

[[metric]]
name = "mean_y"
variable = "rover.y"
kind = "mean"

[[metric]]
name = "end_y"
variable = "rover.y"
kind = "final"

[[metric]]
name = "air"
variable = "rover.lift_off"
kind = "time_true"

[[metric]]
name = "front_air"
variable = "rover.contact_f"
kind = "time_false"
{extra}
"#,
        system = repo().join("system/OspSystemStructure.xml").display(),
        terrain = terrain().display(),
        rover = rover().display(),
    );
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const RUNS: &str = "rover.k_f,rover.c_f,terrain.speed
4348.98,29.19,1.2
2500,10,1.5
8000,120,
3000.5,60,0.8
";

fn runs_csv(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("runs.csv");
    std::fs::write(&p, text).unwrap();
    p
}

fn plan(study: &Path, runs: &Path) -> Result<(Plan, Runs), String> {
    let s = Study::from_toml_file(study).map_err(|e| e.to_string())?;
    let r = Runs::from_csv_file(runs).map_err(|e| e.to_string())?;
    let p = Plan::new(&s, Some(&r)).map_err(|e| e.to_string())?;
    Ok((p, r))
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn threads_and_reuse_do_not_change_a_bit() {
    let d = scratch("threads");
    let study = bump_study(&d, 0.5, "");
    let runs = runs_csv(&d, RUNS);
    let (p, _) = plan(&study, &runs).unwrap();
    assert_eq!((p.steps, p.step, p.runs()), (500, 0.001, 4));
    let one = p.run(&Control {
        threads: Some(1),
        ..Default::default()
    });
    let two = p.run(&Control {
        threads: Some(2),
        ..Default::default()
    });
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.status, Status::Ok, "{}", a.message);
        assert_eq!(bits(&a.metrics), bits(&b.metrics));
    }
    // Each run alone, on instances made for it (no reset), gives the same bits as the runs
    // made one after another on reset instances.
    let lines: Vec<&str> = RUNS.lines().collect();
    for (i, line) in lines[1..].iter().enumerate() {
        let alone = runs_csv(&d, &format!("{}\n{line}\n", lines[0]));
        let (q, _) = plan(&study, &alone).unwrap();
        let r = q.run(&Control::default());
        assert_eq!(bits(&r[0].metrics), bits(&one[i].metrics), "run {i}");
    }
    // The runs differ from each other (the start values reached the FMUs).
    assert_ne!(one[0].metrics[0], one[1].metrics[0]);
    assert_ne!(one[0].metrics[0], one[3].metrics[0]);
}

#[test]
fn metrics_are_the_folds_of_the_series() {
    let d = scratch("series");
    let study = bump_study(
        &d,
        0.6,
        "[series]\nvariables = [\"rover.y_ddot\", \"rover.N_fl\", \"rover.theta_z\", \"rover.y\", \"rover.lift_off\", \"rover.contact_f\"]\nevery = 1\n",
    );
    let runs = runs_csv(&d, RUNS);
    let (p, _) = plan(&study, &runs).unwrap();
    let res = p.run(&Control::default());
    let h = p.step;
    let mut lifted = 0;
    for r in &res {
        assert_eq!(r.status, Status::Ok, "{}", r.message);
        let rows: Vec<&[f64]> = r.series.chunks(6).collect();
        assert_eq!(rows.len(), p.steps + 1);
        let col = |j: usize| rows.iter().map(move |row| row[j]);
        let n = rows.len() as f64;
        let peak = col(0).map(f64::abs).fold(0.0, f64::max);
        let least = col(1).fold(f64::INFINITY, f64::min);
        let most = col(2).fold(f64::NEG_INFINITY, f64::max);
        let (mut s, mut s2) = (0.0, 0.0);
        for y in col(3) {
            s += y;
            s2 += y * y;
        }
        let air = col(4).skip(1).filter(|&b| b != 0.0).count() as f64 * h;
        let front_air = col(5).skip(1).filter(|&b| b == 0.0).count() as f64 * h;
        let want = [
            peak,
            least,
            most,
            (s2 / n).sqrt(),
            s / n,
            rows[rows.len() - 1][3],
            air,
            front_air,
        ];
        assert_eq!(bits(&r.metrics), bits(&want));
        assert!(col(4).all(|b| b == 0.0 || b == 1.0));
        lifted += (air > 0.0) as usize;
    }
    // The 2 cm bump under Mars gravity lifts the wheels of some runs and not of others.
    assert!(
        lifted > 0 && lifted < res.len(),
        "{lifted} of {} runs lift off",
        res.len()
    );
}

#[test]
fn a_refused_run_is_reported_and_the_others_go_on() {
    let d = scratch("refused");
    let study = bump_study(&d, 0.2, "");
    // A negative mass: the rover refuses it at initialisation.
    let runs = runs_csv(&d, "rover.m_r,rover.k_f\n22.18,4000\n-5,4000\n22.18,4000\n");
    let (p, _) = plan(&study, &runs).unwrap();
    for threads in [1, 2] {
        let res = p.run(&Control {
            threads: Some(threads),
            ..Default::default()
        });
        assert_eq!(res[0].status, Status::Ok);
        assert_eq!(res[1].status, Status::Refused);
        assert_eq!(res[2].status, Status::Ok);
        assert!(
            res[1].message.starts_with("rover: fmi2"),
            "{}",
            res[1].message
        );
        assert!(res[1].metrics.iter().all(|x| x.is_nan()));
        assert!(
            res[1]
                .log
                .iter()
                .any(|(f, m)| f == "rover" && m.text.contains("m_r")),
            "{:?}",
            res[1].log
        );
        // The run after the refused one (on a new instance) is as the first.
        assert_eq!(bits(&res[0].metrics), bits(&res[2].metrics));
    }
}

#[test]
fn a_run_over_the_time_limit_is_stopped_and_reported() {
    // 3,000 s of simulated time is seconds of work on any machine: far over the limit, so the
    // outcome does not depend on how fast the machine is.
    let d = scratch("limit");
    let study = bump_study(&d, 3000.0, "");
    let text = std::fs::read_to_string(&study).unwrap();
    std::fs::write(&study, format!("time_limit = 0.05\n{text}")).unwrap();
    let runs = runs_csv(&d, "rover.k_f\n4000\n5000\n");
    let (p, _) = plan(&study, &runs).unwrap();
    let res = p.run(&Control {
        threads: Some(1),
        ..Default::default()
    });
    for r in &res {
        assert_eq!(r.status, Status::TimedOut, "{}", r.message);
        assert!(r.message.contains("time limit of 0.05 s"), "{}", r.message);
        assert!(r.time > 0.0 && r.time < 3000.0);
    }
}

#[test]
fn cancelled_before_the_start_nothing_runs() {
    let d = scratch("cancel");
    let study = bump_study(&d, 0.2, "");
    let runs = runs_csv(&d, RUNS);
    let (p, _) = plan(&study, &runs).unwrap();
    let cancel = AtomicBool::new(true);
    let res = p.run(&Control {
        cancel: Some(&cancel),
        ..Default::default()
    });
    assert!(res.iter().all(|r| r.status == Status::Cancelled));
}

/// The problems of a plan that must be refused.
fn refused(study: &Path, runs: &Path) -> String {
    match plan(study, runs) {
        Ok(_) => panic!("accepted"),
        Err(e) => e,
    }
}

#[test]
fn an_unknown_variable_is_refused_with_its_file_and_line() {
    let d = scratch("unknown");
    let study = bump_study(&d, 0.2, "");
    let runs = runs_csv(&d, "rover.k_f,rover.k_ff\n4000,1\n");
    let e = refused(&study, &runs);
    assert!(
        e.contains(&format!("{} line 1: rover.k_ff", runs.display())),
        "{e}"
    );
    assert!(
        e.contains("FMU rover (") && e.contains("has no variable named k_ff"),
        "{e}"
    );
    // In the study file: the line of the key.
    let study = bump_study(
        &d,
        0.2,
        "[[metric]]\nvariable = \"terrain.hight\"\nkind = \"max\"\n",
    );
    let runs = runs_csv(&d, "rover.k_f\n4000\n");
    let e = refused(&study, &runs);
    let text = std::fs::read_to_string(&study).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("terrain.hight"))
        .unwrap()
        + 1;
    assert!(
        e.contains(&format!("{} line {line}: terrain.hight", study.display())),
        "{e}"
    );
    assert!(
        e.contains("FMU terrain (") && e.contains("no variable named hight"),
        "{e}"
    );
    // An FMU the study does not have.
    let runs = runs_csv(&d, "robot.k_f\n4000\n");
    let e = refused(&bump_study(&d, 0.2, ""), &runs);
    assert!(
        e.contains("no FMU named robot (the study's FMUs: terrain, rover)"),
        "{e}"
    );
}

#[test]
fn a_value_of_the_wrong_type_is_refused() {
    let d = scratch("type");
    let study = bump_study(&d, 0.2, "");
    let runs = runs_csv(&d, "rover.k_f,rover.contact\n4000,2\n4000,2.5\n4000,x\n");
    let e = refused(&study, &runs);
    let r = runs.display();
    assert!(e.contains(&format!("{r} line 3: rover.contact = 2.5: 2.5 is not a whole number, not a value of this Integer variable (contact of FMU rover")), "{e}");
    assert!(e.contains(&format!("{r} line 4: rover.contact = x")), "{e}");
    assert!(!e.contains(&format!("{r} line 2")), "{e}");
    // A Real that is not a number, and a Boolean for a Real, in the study file.
    let runs = runs_csv(&d, "rover.k_f\nfour\n");
    let e = refused(&study, &runs);
    assert!(
        e.contains(&format!(
            "{r} line 2: rover.k_f = four: \"four\" is not a number"
        )),
        "{e}"
    );
    let study = bump_study(&d, 0.2, "[[run]]\n\"rover.k_f\" = true\n");
    let s = Study::from_toml_file(&study).unwrap();
    let e = Plan::new(&s, None).err().unwrap().to_string();
    assert!(
        e.contains("rover.k_f = true: true is a Boolean, not a value of this Real variable"),
        "{e}"
    );
}

#[test]
fn a_value_outside_the_range_is_refused() {
    let d = scratch("range");
    let study = bump_study(&d, 0.2, "");
    let runs = runs_csv(&d, "rover.contact,terrain.profile\n3,3\n2,0\n");
    let e = refused(&study, &runs);
    let r = runs.display();
    assert!(e.contains(&format!("{r} line 2: rover.contact = 3: 3 is outside the variable's range [1, 2] (contact of FMU rover")), "{e}");
    assert!(e.contains(&format!("{r} line 3: terrain.profile = 0: 0 is outside the variable's range [1, 5] (profile of FMU terrain")), "{e}");
    // Too large for an fmi2Integer.
    let runs = runs_csv(&d, "terrain.seed\n4294967296\n");
    let e = refused(&study, &runs);
    assert!(
        e.contains("does not fit the 32 bits of an fmi2Integer"),
        "{e}"
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &p);
        } else {
            std::fs::copy(e.path(), p).unwrap();
        }
    }
}

#[test]
fn an_fmu_that_is_not_fmi2_co_simulation_is_refused() {
    let d = scratch("kind");
    // FMI 3.0.
    let fmi3 = fmu("MARS_ROVER_FMU3", "MarsRover-fmi3.fmu");
    let study = bump_study(
        &d,
        0.2,
        &format!("[[fmu]]\nname = \"rover\"\npath = \"{}\"\n", fmi3.display()),
    );
    let runs = runs_csv(&d, "rover.k_f\n4000\n");
    let e = refused(&study, &runs);
    let text = std::fs::read_to_string(&study).unwrap();
    let line = text
        .lines()
        .collect::<Vec<_>>()
        .iter()
        .rposition(|l| l.contains("name = \"rover\""))
        .unwrap()
        + 1;
    assert!(
        e.contains(&format!(
            "{} line {line}: FMU rover ({}): fmiVersion is \"3.0\": not an FMI 2.0 FMU",
            study.display(),
            fmi3.display()
        )),
        "{e}"
    );
    // Model exchange only: the unpacked rover without its CoSimulation element.
    let me = d.join("me");
    let (p, _) = plan(&bump_study(&d, 0.2, ""), &runs).unwrap();
    drop(p);
    let unpacked = std::env::temp_dir().join(format!("fmi_study_me_src-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&unpacked);
    {
        let f = std::fs::File::open(rover()).unwrap();
        zip::ZipArchive::new(f).unwrap().extract(&unpacked).unwrap();
    }
    copy_dir(&unpacked, &me);
    let _ = std::fs::remove_dir_all(&unpacked);
    let md = me.join("modelDescription.xml");
    let text = std::fs::read_to_string(&md).unwrap();
    let start = text.find("<CoSimulation").unwrap();
    let end = start + text[start..].find("/>").unwrap() + 2;
    std::fs::write(&md, format!("{}{}", &text[..start], &text[end..])).unwrap();
    let study = bump_study(
        &d,
        0.2,
        &format!("[[fmu]]\nname = \"rover\"\npath = \"{}\"\n", me.display()),
    );
    let e = refused(&study, &runs);
    assert!(e.contains(&format!("FMU rover ({}): modelDescription.xml has no CoSimulation element: not a co-simulation FMU", me.display())), "{e}");
    // Not an archive at all.
    let junk = d.join("junk.fmu");
    std::fs::write(&junk, "not a zip").unwrap();
    let study = bump_study(
        &d,
        0.2,
        &format!("[[fmu]]\nname = \"rover\"\npath = \"{}\"\n", junk.display()),
    );
    let e = refused(&study, &runs);
    assert!(e.contains("not a zip archive"), "{e}");
}

#[test]
fn a_connection_between_different_types_is_refused() {
    let d = scratch("connection");
    let study = bump_study(
        &d,
        0.2,
        "[[connection]]\nfrom = \"rover.lift_off\"\nto = \"rover.F_y\"\n",
    );
    let runs = runs_csv(&d, "rover.k_f\n4000\n");
    let e = refused(&study, &runs);
    let text = std::fs::read_to_string(&study).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("from = \"rover.lift_off\""))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("{} line {line}: connection rover.lift_off -> rover.F_y: the types differ: lift_off of FMU rover (", study.display())), "{e}");
    assert!(e.contains("is a Boolean, F_y of FMU rover"), "{e}");
    // An input driven twice, and an output as a destination.
    let study = bump_study(&d, 0.2, "[[connection]]\nfrom = \"terrain.z_fl\"\nto = \"rover.z_rl\"\n\n[[connection]]\nfrom = \"terrain.z_fl\"\nto = \"rover.y\"\n");
    let e = refused(&study, &runs);
    assert!(
        e.contains("rover.z_rl is driven already, by terrain.z_rl"),
        "{e}"
    );
    assert!(
        e.contains("y of FMU rover") && e.contains("is not an input (causality output)"),
        "{e}"
    );
}

#[test]
fn other_bad_studies_are_refused() {
    let d = scratch("other");
    let runs = runs_csv(&d, "rover.k_f\n4000\n");
    // A start value of an output, and of a connected input.
    let study = bump_study(&d, 0.2, "");
    let text = std::fs::read_to_string(&study).unwrap().replace(
        "[start]\n",
        "[start]\n\"rover.y\" = 1.0\n\"rover.z_fl\" = 0.5\n",
    );
    std::fs::write(&study, text).unwrap();
    let e = refused(&study, &runs);
    assert!(
        e.contains("rover.y: y of FMU rover")
            && e.contains("has no start value to set (causality output"),
        "{e}"
    );
    assert!(
        e.contains("rover.z_fl: z_fl of FMU rover") && e.contains("is driven by terrain.z_fl"),
        "{e}"
    );
    // A stop time that is not a whole number of steps; a metric of an unknown kind.
    let study = bump_study(
        &d,
        0.2005,
        "[[metric]]\nvariable = \"rover.y\"\nkind = \"median\"\n",
    );
    let e = Study::from_toml_file(&study).err().unwrap().to_string();
    assert!(e.contains("kind \"median\" is none of max, min"), "{e}");
    let study = bump_study(&d, 0.2005, "");
    let e = refused(&study, &runs);
    assert!(
        e.contains(
            "the stop time 0.2005 is not the start time 0 plus a whole number of steps 0.001"
        ),
        "{e}"
    );
    // A CSV row with a field too many.
    let runs = runs_csv(&d, "rover.k_f\n4000\n4000,5\n");
    let e = Runs::from_csv_file(&runs).err().unwrap().to_string();
    assert!(e.contains("line 3"), "{e}");
    // A TOML syntax error names the file.
    let bad = d.join("bad.toml");
    std::fs::write(&bad, "stop_time = = 2\n").unwrap();
    let e = Study::from_toml_file(&bad).err().unwrap().to_string();
    assert!(
        e.starts_with(&format!("{}: ", bad.display())) && e.contains("line 1"),
        "{e}"
    );
}

#[test]
fn an_input_table_drives_an_unconnected_input() {
    let d = scratch("table");
    // A vertical force pulse on the body on flat ground: y follows it, and with no force the
    // rover stays at rest (y = 0 exactly at every point).
    let extra = "[[input]]\nvariable = \"rover.F_y\"\ntime = [0.0, 0.1, 0.2]\nvalue = [0.0, 20.0, 0.0]\n\n[series]\nvariables = [\"rover.y\"]\n";
    let study = bump_study(&d, 0.3, extra);
    let runs = runs_csv(&d, "terrain.profile,rover.k_f\n1,4000\n");
    let (p, _) = plan(&study, &runs).unwrap();
    let r = &p.run(&Control::default())[0];
    assert_eq!(r.status, Status::Ok, "{}", r.message);
    let y = &r.series;
    assert_eq!(y[0], 0.0);
    assert!(y[150] > 1e-4, "{}", y[150]);
    let study = bump_study(&d, 0.3, "[series]\nvariables = [\"rover.y\"]\n");
    let (p, _) = plan(&study, &runs).unwrap();
    let r = &p.run(&Control::default())[0];
    assert!(r.series.iter().all(|&v| v == 0.0));
}

#[test]
fn the_command_line_writes_the_metrics_of_every_run() {
    let d = scratch("cli");
    let study = bump_study(&d, 0.3, "");
    let runs = runs_csv(&d, RUNS);
    let out = d.join("metrics.csv");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_study"))
        .arg(&study)
        .args([
            "--runs".as_ref(),
            runs.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
        .args(["--threads", "2", "--quiet"])
        .status()
        .unwrap();
    assert!(st.success());
    let (p, _) = plan(&study, &runs).unwrap();
    let want = p.run(&Control::default());
    let mut rd = csv::Reader::from_path(&out).unwrap();
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "run",
            "rover.k_f",
            "rover.c_f",
            "terrain.speed",
            "status",
            "peak_acc",
            "least_load",
            "most_pitch",
            "rms_y",
            "mean_y",
            "end_y",
            "air",
            "front_air",
            "message"
        ]
    );
    let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4);
    for (i, (row, w)) in rows.iter().zip(&want).enumerate() {
        assert_eq!(&row[0], (i + 2).to_string().as_str());
        assert_eq!(&row[4], "ok");
        let got: Vec<f64> = (5..13).map(|j| row[j].parse().unwrap()).collect();
        assert_eq!(bits(&got), bits(&w.metrics));
    }
    assert_eq!(&rows[2][3], "");
    // Bad input: exit status 2, the problems on standard error, nothing written.
    let bad = runs_csv(&d, "rover.k_f,rover.contact\n4000,2.5\n");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_study"))
        .arg(&study)
        .args(["--runs".as_ref(), bad.as_os_str()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("{} line 2: rover.contact = 2.5", bad.display())),
        "{err}"
    );
    assert!(o.stdout.is_empty());
}

#[test]
fn runs_are_labelled_with_their_csv_lines_whatever_the_line_ends() {
    for text in [
        "rover.k_f,rover.c_f\n4000,20\n\n5000,\n",
        "rover.k_f,rover.c_f\r\n4000,20\r\n\r\n5000,\r\n",
        "# a comment\nrover.k_f,rover.c_f\n4000,20\n\n5000,\n",
    ] {
        let r = Runs::from_csv(text, "runs.csv").unwrap();
        let skip = text.starts_with('#') as usize;
        assert_eq!(r.columns[1].1.line, Some(1 + skip), "{text:?}");
        let labels: Vec<&str> = r.rows.iter().map(|r| r.label.as_str()).collect();
        let want = [(2 + skip).to_string(), (4 + skip).to_string()];
        assert_eq!(labels, want, "{text:?}");
        assert_eq!(r.rows[1].cells[1], None);
        assert_eq!(
            r.rows[0].cells[1],
            Some(fmi_study::Value::Text("20".into()))
        );
    }
}

#[test]
fn the_command_line_writes_each_run_s_series() {
    let d = scratch("cli-series");
    let study = bump_study(
        &d,
        0.3,
        "[series]\nvariables = [\"rover.y\", \"rover.lift_off\"]\nevery = 100\n",
    );
    let runs = runs_csv(&d, "rover.k_f\n4000\n6000\n");
    let dir = d.join("series");
    let out = d.join("metrics.csv");
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_study"))
        .arg(&study)
        .args([
            "--runs".as_ref(),
            runs.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ])
        .args(["--series".as_ref(), dir.as_os_str(), "--quiet".as_ref()])
        .status()
        .unwrap();
    assert!(st.success());
    let (p, _) = plan(&study, &runs).unwrap();
    let want = p.run(&Control::default());
    for (label, w) in ["2", "3"].iter().zip(&want) {
        let text = std::fs::read_to_string(dir.join(format!("run-{label}.csv"))).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "time,rover.y,rover.lift_off");
        assert_eq!(lines.len(), 5, "{text}");
        for (j, line) in lines[1..].iter().enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            assert_eq!(v[0], p.time(100 * j));
            assert_eq!(v[1].to_bits(), w.series[2 * j].to_bits());
            assert_eq!(v[2], w.series[2 * j + 1]);
        }
        // The last row is the end of the run: the final value of y.
        assert_eq!(w.series[6].to_bits(), w.metrics[5].to_bits());
    }
}

#[test]
fn missing_and_broken_files_are_refused_not_panicked_on() {
    let d = scratch("files");
    let runs = runs_csv(&d, "rover.k_f\n4000\n");
    // A system file that is not there, one that is not XML, an FMU path that is not there.
    let study = d.join("study.toml");
    std::fs::write(&study, "system = \"nowhere.xml\"\nstop_time = 1.0\n").unwrap();
    let e = Study::from_toml_file(&study).err().unwrap().to_string();
    assert!(
        e.contains("nowhere.xml (named at") && e.contains("line 1): cannot read it"),
        "{e}"
    );
    let broken = d.join("broken.xml");
    std::fs::write(
        &broken,
        "<OspSystemStructure><Simulators><Simulator name=\"a\" source=\"x.fmu\"></Simulators>",
    )
    .unwrap();
    std::fs::write(
        &study,
        format!("system = \"{}\"\nstop_time = 1.0\n", broken.display()),
    )
    .unwrap();
    let e = Study::from_toml_file(&study).err().unwrap().to_string();
    assert!(
        e.contains("broken.xml (named at") && e.contains("line 1:"),
        "{e}"
    );
    let study = bump_study(
        &d,
        0.2,
        "[[fmu]]\nname = \"rover\"\npath = \"no/such.fmu\"\n",
    );
    let e = refused(&study, &runs);
    assert!(
        e.contains("FMU rover (") && e.contains("no/such.fmu): cannot open it"),
        "{e}"
    );
    // A study file that is not there, through the command line: exit status 2, a message.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_study"))
        .arg(d.join("absent.toml"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("absent.toml: cannot read the study file"),
        "{err}"
    );
}
