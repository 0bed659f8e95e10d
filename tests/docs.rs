//! The user documentation cannot drift from the code: docs/variables.md is the one the variable
//! and rule tables generate, every variable is in it and in the FMU's index.html, and the
//! hand-written physics (docs/rover.md, docs/terrain.md) names every variable of its FMU.

use mars_rover::description::{documentation_html, markdown_to_html, model_description};
use mars_rover::fmi2::Model;
use mars_rover::fmu::rover::RoverFmu;
use mars_rover::fmu::terrain::TerrainFmu;
use mars_rover::fmu::variables_markdown;
use mars_rover::variables::Causality;

fn read(rel: &str) -> String {
    std::fs::read_to_string(format!("{}/{rel}", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{rel}: {e}"))
}

#[test]
fn checked_in_variables_md_is_current() {
    assert!(
        read("docs/variables.md") == variables_markdown(),
        "docs/variables.md is stale: run `cargo run --release -p fmu_build`"
    );
}

/// Every variable of M has its row (name, unit, causality, description) in docs/variables.md
/// and in index.html, and every validity rule is listed in both.
fn every_variable_documented<M: Model>(physics: &str) {
    let md = read("docs/variables.md");
    let html = documentation_html::<M>();
    let physics = read(physics);
    let xml = model_description::<M>();
    for v in M::variables() {
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` | {} |", v.name, v.vr)))
            .unwrap_or_else(|| panic!("{} has no row in docs/variables.md", v.name));
        assert!(row.contains(v.description), "{}: description", v.name);
        if let Some(u) = v.unit {
            assert!(row.contains(&format!(" {u} |")), "{}: unit", v.name);
        }
        assert!(
            html.contains(&format!("<td><code>{}</code></td>", v.name)),
            "{} missing from index.html",
            v.name
        );
        assert!(
            physics.contains(&format!("`{}`", v.name)),
            "{} is not explained in the physics documentation",
            v.name
        );
        // The type column is the type the description declares.
        let at = xml
            .find(&format!("<ScalarVariable name=\"{}\"", v.name))
            .expect("declared");
        let element = xml[at..]
            .split('<')
            .nth(2)
            .and_then(|e| e.split([' ', '/', '>']).next())
            .expect("a type element");
        assert!(
            row.contains(&format!("| {element} |")),
            "{}: docs/variables.md's type is not the description's {element}",
            v.name
        );
        if v.causality == Causality::Parameter {
            assert!(row.contains(&format!("| {} |", "parameter")), "{}", v.name);
        }
    }
    let rules = M::parameter_rules();
    assert!(!rules.is_empty());
    for (name, text) in rules {
        assert!(
            md.contains(&format!("- {text}\n")),
            "rule of {name}: {text}"
        );
        assert!(
            html.contains(&format!("<li>{}</li>", text.replace('>', "&gt;"))),
            "rule of {name} missing from index.html: {text}"
        );
        assert!(
            M::variables().iter().any(|v| v.name == name),
            "rule for an unknown parameter {name}"
        );
    }
}

#[test]
fn every_rover_variable_and_rule_is_documented() {
    every_variable_documented::<RoverFmu>("docs/rover.md");
}

#[test]
fn every_terrain_variable_and_rule_is_documented() {
    every_variable_documented::<TerrainFmu>("docs/terrain.md");
}

#[test]
fn index_html_carries_the_physics_quick_start_and_defaults() {
    let html = documentation_html::<RoverFmu>();
    assert!(html.contains("<h2>Quick start</h2>"));
    assert!(html.contains("<h2>Equations of motion</h2>"));
    assert!(html.contains("Ryder"));
    // A default in SI with the thesis's unit beside it, and a switch's named values.
    assert!(html.contains("22.18273246455367 (1.52 slug)"));
    assert!(html.contains("4348.983075287496 (298 lbf/ft)"));
    assert!(html.contains("1 = pinned, 2 = compliant"));
    // The drawing of the vehicle, inline where docs/rover.md shows it.
    let svg = read("docs/vehicle.svg");
    assert!(read("docs/rover.md").contains("](vehicle.svg)\n"));
    assert!(svg.starts_with("<svg ") && svg.contains("ISO 8855"));
    assert!(html.contains(&format!("<p>{svg}</p>")));
    // The rules as validate() words them.
    assert!(html.contains("<li>m_r must be &gt; 0</li>"));
    assert!(html.contains("with front_mount = compliant, k_2 must be &gt; 0"));
}

#[test]
fn markdown_renders_the_subset_the_docs_use() {
    let html = markdown_to_html(
        "# T\n\ntext `a<b` and **bold**, *it*\nmore\n\n```\nx = 1 < 2\n```\n\n\
- one\n  two\n  - sub\n- three\n\n| h | k |\n|---|---|\n| `c` | d \\| e |\n",
    );
    assert_eq!(
        html,
        "<h1>T</h1>\n<p>text <code>a&lt;b</code> and <b>bold</b>, <i>it</i> more</p>\n\
<pre>x = 1 &lt; 2\n</pre>\n<ul>\n<li>one two<ul><li>sub</li></ul></li>\n<li>three</li>\n</ul>\n\
<table>\n<tr><th>h</th><th>k</th></tr>\n<tr><td><code>c</code></td><td>d | e</td></tr>\n</table>\n"
    );
}

/// The spans written in backticks in a piece of Markdown.
fn code_spans(block: &str) -> Vec<&str> {
    block.split('`').skip(1).step_by(2).collect()
}

/// A span that names a file or folder of the repository: path characters only, with a `/` or a
/// file extension the repository uses.
fn is_path(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./-".contains(c))
        && (s.contains('/')
            || [".rs", ".md", ".toml", ".sh", ".py", ".cff"]
                .iter()
                .any(|e| s.ends_with(e)))
}

/// Whether the Rust `source` defines `name`: as a function, type, constant, static or module,
/// or (a name ending in `!`) as a macro. Comment lines do not count.
fn defines(source: &str, name: &str) -> bool {
    let (kinds, name): (&[&str], &str) = match name.strip_suffix('!') {
        Some(m) => (&["macro_rules!"], m),
        None => (
            &[
                "fn", "struct", "enum", "trait", "type", "const", "static", "mod", "union",
            ],
            name,
        ),
    };
    source
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .any(|line| {
            let words: Vec<&str> = line
                .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '!'))
                .filter(|w| !w.is_empty())
                .collect();
            words
                .windows(2)
                .any(|w| kinds.contains(&w[0]) && w[1] == name)
        })
}

/// The paragraphs, list items, table rows and headings of a Markdown text, outside fenced
/// code.
fn blocks(md: &str) -> Vec<String> {
    let (mut blocks, mut block, mut fenced) = (vec![], String::new(), false);
    for line in md.lines() {
        let t = line.trim_start();
        let numbered = t
            .split_once(". ")
            .is_some_and(|(n, _)| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()));
        let fence = t.starts_with("```");
        if fence
            || t.is_empty()
            || t.starts_with("- ")
            || t.starts_with('|')
            || t.starts_with('#')
            || numbered
        {
            blocks.push(std::mem::take(&mut block));
        }
        if fence {
            fenced = !fenced;
        } else if !fenced {
            block.push_str(line);
            block.push('\n');
        }
    }
    blocks.push(block);
    blocks.retain(|b| !b.trim().is_empty());
    blocks
}

/// A span `path.rs::Name`: the file and the item.
fn item_of(s: &str) -> Option<(&str, &str)> {
    s.rsplit_once("::")
        .filter(|(file, _)| file.ends_with(".rs") && is_path(file))
}

/// What a Markdown text names that is not there, under the repository root `root`: a file or
/// folder in backticks that does not exist; an item `path.rs::Name` that the file does not
/// define; a function `fn name` that none of the Rust files its block names defines.
fn naming_problems(md: &str, root: &std::path::Path) -> Vec<String> {
    let source = |file: &str| std::fs::read_to_string(root.join(file)).ok();
    let mut problems = vec![];
    for block in blocks(md) {
        let spans = code_spans(&block);
        let files: Vec<&str> = spans
            .iter()
            .filter_map(|&s| match item_of(s) {
                Some((file, _)) => Some(file),
                None => (is_path(s) && s.ends_with(".rs")).then_some(s),
            })
            .collect();
        for &s in &spans {
            if let Some((file, item)) = item_of(s) {
                match source(file) {
                    Some(src) if defines(&src, item) => {}
                    Some(_) => problems.push(format!("`{s}`: {file} does not define {item}")),
                    None => problems.push(format!("`{s}`: there is no file {file}")),
                }
            } else if let Some(name) = s.strip_prefix("fn ") {
                if !files
                    .iter()
                    .any(|f| source(f).is_some_and(|src| defines(&src, name)))
                {
                    problems.push(format!(
                        "`{s}`: none of the files its block names defines it ({files:?})"
                    ));
                }
            } else if is_path(s) && !root.join(s).exists() {
                problems.push(format!("`{s}`: there is no such file or folder"));
            }
        }
    }
    problems
}

#[test]
fn architecture_md_names_only_what_exists() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let problems = naming_problems(&read("ARCHITECTURE.md"), root);
    assert!(
        problems.is_empty(),
        "ARCHITECTURE.md names what is not there:\n{}",
        problems.join("\n")
    );
}

/// The check of ARCHITECTURE.md finds each kind of wrong name, and only those.
#[test]
fn the_naming_check_finds_what_is_wrong() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let md = "\
Here `src/lib.rs`, `src/fmi/`, `Cargo.toml` and `a value`, but not `src/nowhere.rs`.

- `src/fmi/model.rs::Model` and `src/fmi/model.rs::update`, not `src/fmi/model.rs::Absent`;
  `fn update` is there, `fn absent` not.

```text
`src/fenced.rs` is not read.
```

1. `fn update` with no file in its block.
";
    let mut problems = naming_problems(md, root);
    problems.sort();
    assert_eq!(
        problems,
        [
            "`fn absent`: none of the files its block names defines it ([\"src/fmi/model.rs\", \"src/fmi/model.rs\", \"src/fmi/model.rs\"])",
            "`fn update`: none of the files its block names defines it ([])",
            "`src/fmi/model.rs::Absent`: src/fmi/model.rs does not define Absent",
            "`src/nowhere.rs`: there is no such file or folder",
        ]
    );
}

/// The layers each `crate::` path of `code` names that `forbidden` lists (comments skipped):
/// `crate::a::...` and each member of `crate::{a, b::c}`.
fn named_layers<'a>(code: &str, forbidden: &[&'a str]) -> Vec<&'a str> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = vec![];
    for line in code.lines() {
        let line = line.split("//").next().unwrap_or("");
        for (at, _) in line.match_indices("crate::") {
            let rest = &line[at + "crate::".len()..];
            let names: Vec<String> = match rest.strip_prefix('{') {
                Some(group) => group
                    .split('}')
                    .next()
                    .unwrap_or("")
                    .split(',')
                    .map(ident)
                    .collect(),
                None => vec![ident(rest)],
            };
            for n in names {
                if let Some(f) = forbidden.iter().find(|f| **f == n) {
                    found.push(*f);
                }
            }
        }
    }
    found
}

/// The Rust files at `rel` (a file, or a folder searched recursively).
fn rust_files(rel: &str) -> Vec<std::path::PathBuf> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    if path.is_file() {
        return vec![path];
    }
    let mut files = vec![];
    for entry in std::fs::read_dir(&path).unwrap_or_else(|e| panic!("{rel}: {e}")) {
        let p = entry.unwrap().path();
        if p.is_dir() {
            files.extend(rust_files(
                p.strip_prefix(env!("CARGO_MANIFEST_DIR"))
                    .unwrap()
                    .to_str()
                    .unwrap(),
            ));
        } else if p.extension().is_some_and(|e| e == "rs") {
            files.push(p);
        }
    }
    files
}

/// The dependencies run one way (ARCHITECTURE.md): model and variables <- fmi <- fmi2, fmi3;
/// fmi <- description <- fmu. No layer's code names a layer above it.
#[test]
fn layers_name_only_the_layers_below() {
    let model: &[&str] = &["variables", "fmi", "fmi2", "fmi3", "description", "fmu"];
    let rules: [(&str, &[&str]); 7] = [
        ("src/model", model),
        ("src/num.rs", model),
        (
            "src/variables.rs",
            &["model", "fmi", "fmi2", "fmi3", "description", "fmu"],
        ),
        ("src/fmi", &["fmi2", "fmi3", "description", "fmu"]),
        ("src/fmi2", &["fmi3", "description", "fmu"]),
        ("src/fmi3", &["fmi2", "description", "fmu"]),
        ("src/description", &["fmi2", "fmi3", "fmu"]),
    ];
    let mut problems = vec![];
    for (rel, forbidden) in rules {
        for file in rust_files(rel) {
            let code = std::fs::read_to_string(&file).unwrap();
            for layer in named_layers(&code, forbidden) {
                problems.push(format!("{} names crate::{layer}", file.display()));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_layer_check_reads_paths_and_groups() {
    let code = "use crate::fmi2::ffi;\nuse crate::{fmi, fmu::rover};\n// crate::description\nlet x = $crate::description::f();\n";
    assert_eq!(
        named_layers(code, &["fmi2", "fmu", "description"]),
        ["fmi2", "fmu", "description"]
    );
    assert!(named_layers(code, &["model"]).is_empty());
}
