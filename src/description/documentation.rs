//! The documentation, generated from the same tables as the descriptions: a model's interface
//! in Markdown (docs/variables.md, [`interface_markdown`]), documentation/index.html
//! ([`documentation_html`]), and the Markdown-to-HTML conversion the project's documentation
//! is written for ([`markdown_to_html`]).

use super::{causality_name, variability_name};
use crate::fmi::model::Model;
use crate::variables::{Access, Variable};

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A variable's start value as the documentation shows it: SI, with the display unit's value
/// where there is one, and a switch's value with its name. Empty without a start value.
fn start_text<M: Model>(v: &Variable<M>) -> String {
    if !v.has_start() {
        return String::new();
    }
    let info = M::info();
    let start = M::new();
    match v.access {
        Access::Real(g, _) => {
            let x = g(&start);
            let disp = v
                .display_unit
                .and_then(|d| {
                    info.units
                        .iter()
                        .find(|u| Some(u.name) == v.unit)?
                        .display
                        .iter()
                        .find(|x| x.name == d)
                })
                .map(|d| format!(" ({} {})", round_sig(d.factor * x + d.offset, 6), d.name))
                .unwrap_or_default();
            format!("{x}{disp}")
        }
        Access::Boolean(g, _) => g(&start).to_string(),
        Access::Integer(g, _) => g(&start).to_string(),
        Access::Enumeration(ty, g, _) => {
            let x = g(&start);
            let name = ty
                .items
                .iter()
                .find(|i| i.value == x)
                .map_or("", |i| i.name);
            format!("{x} ({name})")
        }
    }
}

/// A variable's type as modelDescription.xml declares it (tests/docs.rs checks the two agree),
/// and the values it takes where they are restricted (a switch's named values).
fn type_text<M: Model>(v: &Variable<M>) -> (&'static str, String) {
    match v.access {
        Access::Real(..) => ("Real", String::new()),
        Access::Integer(..) => ("Integer", String::new()),
        Access::Boolean(..) => ("Boolean", String::new()),
        Access::Enumeration(e, _, _) => {
            // FMI 2.0 declares a switch as an Integer with min and max (libcosim ignores
            // Enumerations); its values are named here.
            let items: Vec<String> = e
                .items
                .iter()
                .map(|i| format!("{} = {}", i.value, i.name))
                .collect();
            ("Integer", items.join(", "))
        }
    }
}

/// The rules a parameter must keep, joined.
fn rules_of(rules: &[(&'static str, String)], name: &str) -> String {
    rules
        .iter()
        .filter(|(n, _)| *n == name)
        .map(|(_, r)| r.as_str())
        .collect::<Vec<_>>()
        .join("; ")
}

/// A switch: its name and its (value, name, meaning) items.
type Switch = (&'static str, Vec<(i32, &'static str, &'static str)>);

/// The named values of every switch (what each value means).
fn switch_items<M: Model>() -> Vec<Switch> {
    M::variables()
        .iter()
        .filter_map(|v| match v.access {
            Access::Enumeration(e, _, _) => Some((
                v.name,
                e.items
                    .iter()
                    .map(|i| (i.value, i.name, i.description))
                    .collect(),
            )),
            _ => None,
        })
        .collect()
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// Model M's interface in Markdown: every variable (name, type, unit, causality, variability,
/// start, values, validity rule, meaning), what each switch value means, and every validity
/// rule. Generated from the variable table and the rule table, so it cannot drift.
pub fn interface_markdown<M: Model>() -> String {
    let info = M::info();
    let rules = M::parameter_rules();
    let mut out = format!(
        "## {name}\n\n{desc}.\n\nFMI 2.0 and FMI 3.0, co-simulation and model exchange, modelIdentifier \
`{name}`, default experiment {} s to {} s, step {} s. The switches are Integers in FMI 2.0 and \
Enumerations (the same values) in FMI 3.0.\n\n",
        info.default_experiment.0,
        info.default_experiment.1,
        info.default_experiment.2,
        name = info.model_name,
        desc = info.description,
    );
    out.push_str(
        "| name | vr | type | unit | causality | variability | start | values | valid when | meaning |\n\
|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for v in M::variables() {
        let (ty, values) = type_text(v);
        out.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            v.name,
            v.vr,
            ty,
            v.unit.unwrap_or(""),
            causality_name(v.causality),
            variability_name(v.variability),
            md_cell(&start_text(v)),
            md_cell(&values),
            md_cell(&rules_of(&rules, v.name)),
            md_cell(v.description)
        ));
    }
    let switches = switch_items::<M>();
    if !switches.is_empty() {
        out.push_str(
            "\n### Switches\n\nParameters whose values are named; set them by their number (any \
other value is refused with fmi2Error, naming the variable).\n\n",
        );
        for (name, items) in switches {
            out.push_str(&format!("- `{name}`:\n"));
            for (value, item, desc) in items {
                out.push_str(&format!("  - {value} = `{item}`: {desc}\n"));
            }
        }
    }
    out.push_str(
        "\n### Validity rules\n\nChecked at fmi2ExitInitializationMode and, for a tunable \
parameter set later, at the next fmi2DoStep; a broken rule is refused with fmi2Error and a \
message naming the parameter, and nothing changes.\n\n",
    );
    for (_, text) in &rules {
        out.push_str(&format!("- {text}\n"));
    }
    out
}

/// Inline Markdown: `code`, **bold**, *italic*, [text](url), backslash escapes; the rest escaped.
fn md_inline(s: &str) -> String {
    let mut out = String::new();
    let mut rest = s;
    while let Some(c) = rest.chars().next() {
        let closing = |pat: &str, from: usize| rest[from..].find(pat).map(|i| i + from);
        if c == '\\' && rest.len() > 1 {
            let next = rest[1..].chars().next().expect("non-empty");
            out.push_str(&esc(&next.to_string()));
            rest = &rest[1 + next.len_utf8()..];
            continue;
        } else if c == '`' {
            if let Some(e) = closing("`", 1) {
                out.push_str(&format!("<code>{}</code>", esc(&rest[1..e])));
                rest = &rest[e + 1..];
                continue;
            }
        } else if rest.starts_with("**") {
            if let Some(e) = closing("**", 2) {
                out.push_str(&format!("<b>{}</b>", md_inline(&rest[2..e])));
                rest = &rest[e + 2..];
                continue;
            }
        } else if c == '*' {
            if let Some(e) = closing("*", 1) {
                out.push_str(&format!("<i>{}</i>", md_inline(&rest[1..e])));
                rest = &rest[e + 1..];
                continue;
            }
        } else if c == '[' {
            if let Some(m) = closing("](", 1) {
                if let Some(e) = closing(")", m) {
                    out.push_str(&format!(
                        "<a href=\"{}\">{}</a>",
                        esc(&rest[m + 2..e]),
                        md_inline(&rest[1..m])
                    ));
                    rest = &rest[e + 1..];
                    continue;
                }
            }
        }
        out.push_str(&esc(&c.to_string()));
        rest = &rest[c.len_utf8()..];
    }
    out
}

/// docs/vehicle.svg, the drawing docs/rover.md shows: index.html carries it inline.
const VEHICLE_SVG: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/vehicle.svg"));

/// The Markdown the project's documentation is written in, as HTML: headings, paragraphs,
/// fenced code blocks, bullet lists (two levels), tables and inline markup; the image line
/// `![...](vehicle.svg)` is the drawing itself.
pub fn markdown_to_html(md: &str) -> String {
    let mut out = String::new();
    let mut lines = md.lines().peekable();
    let mut para: Vec<&str> = vec![];
    let flush = |para: &mut Vec<&str>, out: &mut String| {
        if !para.is_empty() {
            out.push_str(&format!("<p>{}</p>\n", md_inline(&para.join(" "))));
            para.clear();
        }
    };
    while let Some(line) = lines.next() {
        let t = line.trim_end();
        if t.starts_with("```") {
            flush(&mut para, &mut out);
            out.push_str("<pre>");
            for l in lines.by_ref() {
                if l.trim_end().starts_with("```") {
                    break;
                }
                out.push_str(&esc(l));
                out.push('\n');
            }
            out.push_str("</pre>\n");
        } else if let Some(h) = ["#### ", "### ", "## ", "# "]
            .iter()
            .find(|h| t.starts_with(*h))
        {
            flush(&mut para, &mut out);
            let level = h.len() - 1;
            out.push_str(&format!(
                "<h{level}>{}</h{level}>\n",
                md_inline(&t[h.len()..])
            ));
        } else if t.starts_with('|') {
            flush(&mut para, &mut out);
            out.push_str("<table>\n");
            let mut row = 0;
            let mut next = Some(t);
            while let Some(r) = next {
                let cells = table_cells(r);
                if !cells
                    .iter()
                    .all(|c| c.trim().chars().all(|c| c == '-' || c == ':'))
                {
                    let tag = if row == 0 { "th" } else { "td" };
                    out.push_str("<tr>");
                    for c in cells {
                        out.push_str(&format!("<{tag}>{}</{tag}>", md_inline(c.trim())));
                    }
                    out.push_str("</tr>\n");
                }
                row += 1;
                next = lines.next_if(|l| l.starts_with('|'));
            }
            out.push_str("</table>\n");
        } else if let Some(first) = t.strip_prefix("- ") {
            flush(&mut para, &mut out);
            out.push_str("<ul>\n");
            let mut item = first.to_string();
            let mut sub: Vec<String> = vec![];
            loop {
                match lines.peek().map(|l| l.trim_end()) {
                    Some(l) if l.starts_with("  - ") => sub.push(l["  - ".len()..].to_string()),
                    Some(l) if l.starts_with("    ") && !sub.is_empty() => {
                        let last = sub.last_mut().expect("non-empty");
                        last.push(' ');
                        last.push_str(l.trim());
                    }
                    Some(l) if l.starts_with("  ") && !l.trim().is_empty() => {
                        item.push(' ');
                        item.push_str(l.trim());
                    }
                    Some(l) if l.starts_with("- ") => {
                        out.push_str(&list_item(&item, &sub));
                        item = l["- ".len()..].to_string();
                        sub.clear();
                    }
                    _ => break,
                }
                lines.next();
            }
            out.push_str(&list_item(&item, &sub));
            out.push_str("</ul>\n");
        } else if t.is_empty() {
            flush(&mut para, &mut out);
        } else if t.starts_with("![") && t.ends_with("](vehicle.svg)") {
            flush(&mut para, &mut out);
            out.push_str(&format!("<p>{VEHICLE_SVG}</p>\n"));
        } else {
            para.push(t);
        }
    }
    flush(&mut para, &mut out);
    out
}

/// The cells of a table row `| a | b |`, split at every `|` not escaped as `\|`.
fn table_cells(row: &str) -> Vec<&str> {
    let row = row.trim().trim_start_matches('|');
    let row = row.strip_suffix('|').unwrap_or(row);
    let mut cells = vec![];
    let (mut start, mut escaped) = (0, false);
    for (i, c) in row.char_indices() {
        if c == '|' && !escaped {
            cells.push(&row[start..i]);
            start = i + 1;
        }
        escaped = c == '\\';
    }
    cells.push(&row[start..]);
    cells
}

fn list_item(item: &str, sub: &[String]) -> String {
    let mut s = format!("<li>{}", md_inline(item));
    if !sub.is_empty() {
        s.push_str("<ul>");
        for x in sub {
            s.push_str(&format!("<li>{}</li>", md_inline(x)));
        }
        s.push_str("</ul>");
    }
    s.push_str("</li>\n");
    s
}

/// documentation/index.html: the model's documentation (quick start, physics: the same
/// Markdown as docs/ in the repository) and its interface table and validity rules, generated
/// from the same tables as modelDescription.xml.
pub fn documentation_html<M: Model>() -> String {
    let info = M::info();
    let body = markdown_to_html(&interface_markdown::<M>());
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{name}</title>\n\
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}}\
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:0.2em 0.5em;vertical-align:top}}\
pre{{background:#f4f4f4;padding:0.5em}}</style>\n</head>\n<body>\n\
<p>FMI 2.0 and FMI 3.0, co-simulation and model exchange, model version {version}, GUID (FMI 2.0) \
<code>{guid}</code>, instantiationToken (FMI 3.0) <code>{token}</code>, license {license}.</p>\n\
{doc}\n<h1>Variables</h1>\n{body}</body>\n</html>\n",
        name = esc(info.model_name),
        version = esc(info.version),
        guid = esc(M::guid()),
        token = esc(M::instantiation_token()),
        license = esc(info.license),
        doc = markdown_to_html(info.documentation),
    )
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let p = digits - 1 - x.abs().log10().floor() as i32;
    let f = 10f64.powi(p);
    (x * f).round() / f
}
