//! The user documentation cannot drift from the code: docs/variables.md is the one the variable
//! and rule tables generate, every variable is in it and in the FMU's index.html, and the
//! hand-written physics (docs/rover.md, docs/terrain.md) names every variable of its FMU.

use mars_rover::description::{
    documentation_html, markdown_to_html, model_description, variables_markdown,
};
use mars_rover::fmi2::Model;
use mars_rover::rover::RoverFmu;
use mars_rover::terrain::TerrainFmu;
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
