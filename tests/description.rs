//! The checked-in modelDescription.xml (FMI 2.0 and FMI 3.0) is the one the variable table
//! generates, and the descriptions are well formed in the ways the standards' schemas and tools
//! rely on.

use mars_rover::description::{dependencies, documentation_html, fmi3, model_description};
use mars_rover::fmi::dependencies::{Dependencies, DependencyKind};
use mars_rover::fmi2::Model;
use mars_rover::fmu::rover::RoverFmu;
use mars_rover::fmu::terrain::TerrainFmu;
use mars_rover::variables::{Access, Causality};

#[test]
fn checked_in_model_description_is_current() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/modelDescription.xml"
    );
    let checked_in = std::fs::read_to_string(path).expect("modelDescription/modelDescription.xml");
    let generated = model_description::<RoverFmu>();
    assert!(
        checked_in == generated,
        "modelDescription/modelDescription.xml is stale: run `cargo run --release -p fmu_build`"
    );
}

#[test]
fn checked_in_terrain_description_is_current() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/Terrain/modelDescription.xml"
    );
    let checked_in =
        std::fs::read_to_string(path).expect("modelDescription/Terrain/modelDescription.xml");
    assert!(
        checked_in == model_description::<mars_rover::fmu::terrain::TerrainFmu>(),
        "modelDescription/Terrain/modelDescription.xml is stale: run `cargo run --release -p fmu_build`"
    );
}

#[test]
fn guid_follows_the_content() {
    let a = mars_rover::description::guid::<RoverFmu>();
    assert_eq!(a, RoverFmu::guid());
    assert!(model_description::<RoverFmu>().contains(&format!("guid=\"{a}\"")));
    // Same content, same GUID: deterministic across calls.
    assert_eq!(a, mars_rover::description::guid::<RoverFmu>());
}

#[test]
fn doubles_read_back_to_the_same_bits() {
    let xml = model_description::<RoverFmu>();
    let m = RoverFmu::new();
    for v in RoverFmu::variables() {
        if let mars_rover::variables::Access::Real(get, _) = v.access {
            if !v.has_start() {
                continue;
            }
            let key = format!("name=\"{}\"", v.name);
            let at = xml.find(&key).unwrap();
            let rest = &xml[at..];
            let s = rest.find("start=\"").unwrap() + 7;
            let e = rest[s..].find('"').unwrap() + s;
            let parsed: f64 = rest[s..e].parse().unwrap();
            assert_eq!(parsed.to_bits(), get(&m).to_bits(), "{}", v.name);
        }
    }
}

#[test]
fn documentation_lists_every_variable_with_its_default() {
    let html = documentation_html::<RoverFmu>();
    for v in RoverFmu::variables() {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{}",
            v.name
        );
    }
    // The thesis's numbers in their customary units next to SI.
    assert!(html.contains("22.18273246455367 (1.52 slug)"));
    assert!(html.contains("4348.983075287496 (298 lbf/ft)"));
    assert!(html.contains("Ryder"));
}

#[test]
fn start_values_print_as_the_si_decimals_of_the_parameter_table() {
    // The vehicle's defaults as the model specification's parameter table writes them in SI
    // (exact conversions of the thesis's inches, slugs, lbf/ft).
    let table = [
        ("m_r", "22.18273246455367"),
        ("I_xx", "5.057200947276123"),
        ("I_zz", "9.043305715370439"),
        ("a", "0.56515"),
        ("b", "0.88265"),
        ("l_1", "0.5334"),
        ("l_2", "0.5842"),
        ("h", "0.254"),
        ("g", "9.825789473684212"),
        ("k_r", "4348.983075287496"),
        ("k_f", "4348.983075287496"),
        ("c_r", "29.187805874412724"),
        ("c_f", "29.187805874412724"),
    ];
    let xml = model_description::<RoverFmu>();
    for (name, decimal) in table {
        let at = xml
            .find(&format!("name=\"{name}\""))
            .unwrap_or_else(|| panic!("{name} is not in the description"));
        let rest = &xml[at..];
        let s = rest.find("start=\"").unwrap() + 7;
        let e = rest[s..].find('"').unwrap() + s;
        assert_eq!(&rest[s..e], decimal, "start value of {name}");
    }
}

#[test]
fn dates_are_utc_xs_date_times() {
    use mars_rover::description::date_time_utc;
    // References: GNU `date -u -d @N +%Y-%m-%dT%H:%M:%SZ`.
    for (epoch, want) in [
        (0, "1970-01-01T00:00:00Z"),
        (951_782_400, "2000-02-29T00:00:00Z"),
        (1_234_567_890, "2009-02-13T23:31:30Z"),
        (4_102_444_799, "2099-12-31T23:59:59Z"),
        (-1, "1969-12-31T23:59:59Z"),
        (1_781_500_000, "2026-06-15T05:06:40Z"),
    ] {
        assert_eq!(date_time_utc(epoch), want, "{epoch}");
    }
}

#[test]
fn the_dated_description_differs_only_by_its_date() {
    use mars_rover::description::model_description_dated;
    for (plain, dated) in [
        (
            model_description::<RoverFmu>(),
            model_description_dated::<RoverFmu>(Some(1_234_567_890)),
        ),
        (
            model_description::<mars_rover::fmu::terrain::TerrainFmu>(),
            model_description_dated::<mars_rover::fmu::terrain::TerrainFmu>(Some(1_234_567_890)),
        ),
    ] {
        let attr = " generationDateAndTime=\"2009-02-13T23:31:30Z\"";
        assert_eq!(dated.matches(attr).count(), 1);
        assert_eq!(dated.replacen(attr, "", 1), plain);
        assert!(!plain.contains("generationDateAndTime"));
    }
    assert_eq!(
        model_description_dated::<RoverFmu>(None),
        model_description::<RoverFmu>()
    );
}

/// The checked-in FMI 3.0 description of M at `rel` is the one the table generates.
fn fmi3_checked_in_is_current<M: Model>(rel: &str) {
    let path = format!("{}/{rel}", env!("CARGO_MANIFEST_DIR"));
    let checked_in = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{rel}: {e}"));
    assert!(
        checked_in == fmi3::model_description::<M>(),
        "{rel} is stale: run `cargo run --release -p fmu_build`"
    );
}

#[test]
fn checked_in_fmi3_descriptions_are_current() {
    fmi3_checked_in_is_current::<RoverFmu>("modelDescription/fmi3/modelDescription.xml");
    fmi3_checked_in_is_current::<TerrainFmu>("modelDescription/fmi3/Terrain/modelDescription.xml");
}

/// The element of the variable `name` in an FMI 3.0 description.
fn element<'a>(xml: &'a str, name: &str) -> &'a str {
    let at = xml
        .find(&format!(" name=\"{name}\" "))
        .unwrap_or_else(|| panic!("{name} is not declared"));
    let start = xml[..at].rfind('<').unwrap();
    &xml[start..at + xml[at..].find("/>").unwrap()]
}

/// Every variable of the table is declared with its FMI 3.0 type, value reference, unit and
/// start value; every switch's type declares its items; the independent variable is one more.
fn every_variable_has_its_fmi3_type<M: Model>() {
    let xml = fmi3::model_description::<M>();
    let m = M::new();
    for v in M::variables() {
        let e = element(&xml, v.name);
        let (tag, start) = match v.access {
            Access::Real(g, _) => ("Float64", g(&m).to_string()),
            Access::Integer(g, _) => ("Int32", g(&m).to_string()),
            Access::Boolean(g, _) => ("Boolean", g(&m).to_string()),
            Access::Enumeration(ty, g, _) => {
                assert!(e.contains(&format!(" declaredType=\"{}\"", ty.name)), "{e}");
                let at = xml
                    .find(&format!("<EnumerationType name=\"{}\">", ty.name))
                    .unwrap_or_else(|| panic!("no EnumerationType {}", ty.name));
                let decl = &xml[at..at + xml[at..].find("</EnumerationType>").unwrap()];
                assert_eq!(
                    decl.matches("<Item ").count(),
                    ty.items.len(),
                    "{}",
                    ty.name
                );
                for i in ty.items {
                    let item = format!("<Item name=\"{}\" value=\"{}\"", i.name, i.value);
                    assert!(decl.contains(&item), "{}: {item}", ty.name);
                }
                ("Enumeration", g(&m).to_string())
            }
        };
        assert!(e.starts_with(&format!("<{tag} name=\"{}\"", v.name)), "{e}");
        assert!(e.contains(&format!(" valueReference=\"{}\"", v.vr)), "{e}");
        match v.unit {
            Some(u) => assert!(e.contains(&format!(" unit=\"{u}\"")), "{e}"),
            None => assert!(!e.contains(" unit="), "{e}"),
        }
        assert_eq!(
            e.contains(&format!(" start=\"{start}\"")),
            v.has_start(),
            "{e}"
        );
        assert!(e.contains(" initial="), "{e}");
    }
    let time = element(&xml, "time");
    let vr = fmi3::time_value_reference::<M>();
    assert!(time.starts_with(&format!(
        "<Float64 name=\"time\" valueReference=\"{vr}\" description=\"Simulation time\" \
         causality=\"independent\" variability=\"continuous\""
    )));
    assert!(!time.contains("initial") && !time.contains("start"));
    assert_eq!(xml.matches("causality=\"independent\"").count(), 1);
    assert_eq!(
        xml.matches("<Float64 ").count()
            + xml.matches("<Int32 ").count()
            + xml.matches("<Boolean ").count()
            + xml.matches("<Enumeration ").count(),
        M::variables().len() + 1
    );
}

#[test]
fn every_table_variable_has_its_fmi3_type() {
    every_variable_has_its_fmi3_type::<RoverFmu>();
    every_variable_has_its_fmi3_type::<TerrainFmu>();
}

#[test]
fn the_token_is_not_the_guid_and_follows_the_content() {
    for (token, guid, xml, xml2) in [
        (
            fmi3::token::<RoverFmu>(),
            RoverFmu::guid(),
            fmi3::model_description::<RoverFmu>(),
            model_description::<RoverFmu>(),
        ),
        (
            fmi3::token::<TerrainFmu>(),
            TerrainFmu::guid(),
            fmi3::model_description::<TerrainFmu>(),
            model_description::<TerrainFmu>(),
        ),
    ] {
        assert_ne!(token, guid);
        // The GUID's format: {8-4-4-4-12 hex digits}.
        let groups: Vec<usize> = token
            .trim_matches(['{', '}'])
            .split('-')
            .map(|g| {
                assert!(g.chars().all(|c| c.is_ascii_hexdigit()), "{token}");
                g.len()
            })
            .collect();
        assert_eq!(groups, [8, 4, 4, 4, 12], "{token}");
        assert!(xml.contains(&format!(" instantiationToken=\"{token}\" ")));
        assert!(!xml.contains(" guid=") && !xml2.contains(&token));
    }
    assert_eq!(fmi3::token::<RoverFmu>(), RoverFmu::instantiation_token());
    assert_eq!(
        fmi3::token::<TerrainFmu>(),
        TerrainFmu::instantiation_token()
    );
    // Other content, another token.
    assert_ne!(fmi3::token::<RoverFmu>(), fmi3::token::<TerrainFmu>());
}

#[test]
fn the_dated_fmi3_description_differs_only_by_its_date() {
    let plain = fmi3::model_description::<TerrainFmu>();
    let dated = fmi3::model_description_dated::<TerrainFmu>(Some(1_234_567_890));
    let attr = " generationDateAndTime=\"2009-02-13T23:31:30Z\"";
    assert_eq!(dated.matches(attr).count(), 1);
    assert_eq!(dated.replacen(attr, "", 1), plain);
    assert_eq!(fmi3::model_description_dated::<TerrainFmu>(None), plain);
}

/// The value references the ModelStructure's elements `tag` list, in order.
fn structure_list(xml: &str, tag: &str) -> Vec<u32> {
    xml.split(&format!("<{tag} valueReference=\""))
        .skip(1)
        .map(|e| e[..e.find('"').unwrap()].parse().unwrap())
        .collect()
}

/// Output lists exactly the outputs in table order; ContinuousStateDerivative the state
/// derivatives in state-vector order, each the derivative of its state; EventIndicator the
/// event indicators in the order of the event-indicator vector.
fn structure_lists_exactly<M: Model>() {
    let xml = fmi3::model_description::<M>();
    let vars = M::variables();
    let vr = |name: &str| vars.iter().find(|v| v.name == name).unwrap().vr;
    let outputs: Vec<u32> = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    assert_eq!(structure_list(&xml, "Output"), outputs);
    let derivatives: Vec<u32> = M::states().iter().map(|(_, d)| vr(d)).collect();
    assert_eq!(
        structure_list(&xml, "ContinuousStateDerivative"),
        derivatives
    );
    for (state, derivative) in M::states() {
        let e = element(&xml, derivative);
        assert!(e.contains(&format!(" derivative=\"{}\"", vr(state))), "{e}");
    }
    let indicators: Vec<u32> = M::event_indicator_variables()
        .iter()
        .map(|n| vr(n))
        .collect();
    assert_eq!(indicators.len(), M::event_indicator_count());
    assert_eq!(structure_list(&xml, "EventIndicator"), indicators);
    // Event indicators are never InitialUnknowns.
    for i in indicators {
        assert!(!structure_list(&xml, "InitialUnknown").contains(&i));
    }
}

#[test]
fn fmi3_structure_lists_exactly_the_outputs_derivatives_and_event_indicators() {
    structure_lists_exactly::<RoverFmu>();
    structure_lists_exactly::<TerrainFmu>();
    assert_eq!(RoverFmu::event_indicator_variables().len(), 6);
}

#[test]
fn fmi3_capabilities_follow_the_design() {
    let flags = |xml: &str, element: &str| -> String {
        let at = xml.find(&format!("<{element} ")).unwrap();
        xml[at..at + xml[at..].find('>').unwrap()].to_string()
    };
    for (xml, early) in [
        (fmi3::model_description::<RoverFmu>(), "true"),
        (fmi3::model_description::<TerrainFmu>(), "false"),
    ] {
        let cs = flags(&xml, "CoSimulation");
        let me = flags(&xml, "ModelExchange");
        for f in [
            "canGetAndSetFMUState=\"true\"",
            "canSerializeFMUState=\"true\"",
            "providesDirectionalDerivatives=\"true\"",
            "providesAdjointDerivatives=\"true\"",
        ] {
            assert!(cs.contains(f) && me.contains(f), "{f}");
        }
        for f in [
            "canHandleVariableCommunicationStepSize=\"true\"",
            "maxOutputDerivativeOrder=\"1\"",
            "hasEventMode=\"true\"",
            "providesIntermediateUpdate=\"false\"",
            "canReturnEarlyAfterIntermediateUpdate=\"false\"",
        ] {
            assert!(cs.contains(f), "{f}");
        }
        assert!(cs.contains(&format!("mightReturnEarlyFromDoStep=\"{early}\"")));
        assert!(me.contains("needsCompletedIntegratorStep=\"false\""));
        assert!(xml.contains("fmiVersion=\"3.0\""));
    }
}

#[test]
fn time_comes_after_the_table() {
    assert_eq!(fmi3::time_value_reference::<RoverFmu>(), 82);
    assert_eq!(fmi3::time_value_reference::<TerrainFmu>(), 20);
    for v in RoverFmu::variables() {
        assert!(v.vr < fmi3::time_value_reference::<RoverFmu>());
    }
}

/// The text encodes the table and reads back to the same table, for both models.
fn round_trip<M: Model>() {
    let text = dependencies::encode::<M>();
    let d = Dependencies::parse(&text).expect("parses");
    assert_eq!(d.to_string(), text);
    assert_eq!(
        Dependencies::parse(&d.to_string()).unwrap().to_string(),
        text
    );
    assert_eq!(M::dependencies().to_string(), text);
}

#[test]
fn encode_and_parse_round_trip() {
    round_trip::<RoverFmu>();
    round_trip::<TerrainFmu>();
}

/// The (valueReference, dependencies, dependenciesKind) of the elements `tag` of an FMI 3.0
/// ModelStructure.
fn listed(xml: &str, tag: &str) -> Vec<(u32, Vec<(u32, DependencyKind)>)> {
    let attr = |e: &str, name: &str| -> String {
        let at = e.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
        e[at..at + e[at..].find('"').unwrap()].to_string()
    };
    let names = [
        "independent",
        "constant",
        "fixed",
        "tunable",
        "discrete",
        "dependent",
    ];
    xml.split(&format!("<{tag} "))
        .skip(1)
        .map(|e| {
            let e = &format!(" {}", &e[..e.find("/>").unwrap()]);
            let deps = attr(e, "dependencies");
            let kinds = attr(e, "dependenciesKind");
            let pairs = deps
                .split_whitespace()
                .zip(kinds.split_whitespace())
                .map(|(k, kind)| {
                    let code = names.iter().position(|n| *n == kind).unwrap() as u8;
                    (k.parse().unwrap(), DependencyKind::from_code(code).unwrap())
                })
                .collect();
            (attr(e, "valueReference").parse().unwrap(), pairs)
        })
        .collect()
}

/// `of` answers for exactly the unknowns of the description's ModelStructure, with the
/// dependencies it lists: those after initialisation where an unknown is listed twice.
fn of_agrees_with_the_description<M: Model>() {
    let xml = fmi3::model_description::<M>();
    let d = M::dependencies();
    let mut seen = vec![];
    for tag in ["Output", "ContinuousStateDerivative", "EventIndicator"] {
        for (vr, deps) in listed(&xml, tag) {
            assert_eq!(d.of(vr), Some(&deps[..]), "{tag} {vr}");
            seen.push(vr);
        }
    }
    for (vr, deps) in listed(&xml, "InitialUnknown") {
        if !seen.contains(&vr) {
            assert_eq!(d.of(vr), Some(&deps[..]), "InitialUnknown {vr}");
            seen.push(vr);
        }
    }
    seen.sort_unstable();
    assert_eq!(d.unknowns().collect::<Vec<_>>(), seen);
}

#[test]
fn of_agrees_with_the_generated_description() {
    of_agrees_with_the_description::<RoverFmu>();
    of_agrees_with_the_description::<TerrainFmu>();
}

#[test]
fn dependencies_follow_the_physics() {
    let vr = |name: &str| {
        RoverFmu::variables()
            .iter()
            .find(|v| v.name == name)
            .unwrap()
            .vr
    };
    let knowns = |name: &str| -> Vec<u32> {
        let d = RoverFmu::dependencies().of(vr(name)).unwrap();
        d.iter().map(|p| p.0).collect()
    };
    // The displacements are states: no known of their own after initialisation.
    for name in ["y", "theta_x", "theta_z"] {
        assert_eq!(knowns(name), [], "{name}");
    }
    // The rear-left spring is compressed by its own ground only (and the body's states);
    // its total load adds the damper, so the ground's rate under it.
    let spring = knowns("switch_spring_rl");
    assert!(spring.contains(&vr("z_rl")) && spring.contains(&vr("y")));
    for other in ["z_rr", "z_fl", "z_fr", "zdot_rl", "F_y"] {
        assert!(!spring.contains(&vr(other)), "{other}");
    }
    let load = knowns("switch_load_rl");
    assert!(load.contains(&vr("zdot_rl")) && !load.contains(&vr("zdot_rr")));
    // The rover is time-invariant; the terrain moves with the time alone.
    let time = fmi3::time_value_reference::<RoverFmu>();
    assert!(RoverFmu::dependencies()
        .unknowns()
        .all(|u| RoverFmu::dependencies()
            .of(u)
            .unwrap()
            .iter()
            .all(|p| p.0 != time)));
    let time = fmi3::time_value_reference::<TerrainFmu>();
    for v in TerrainFmu::variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        assert_eq!(
            TerrainFmu::dependencies().of(v.vr),
            Some(&[(time, DependencyKind::Dependent)][..]),
            "{}",
            v.name
        );
    }
}
