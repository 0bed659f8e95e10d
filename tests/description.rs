//! The checked-in modelDescription.xml is the one the variable table generates, and the
//! description is well formed in the ways the standard's schema and tools rely on.

use mars_rover::description::{documentation_html, model_description};
use mars_rover::fmi2::Model;
use mars_rover::rover::RoverFmu;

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
        checked_in == model_description::<mars_rover::terrain::TerrainFmu>(),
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
            model_description::<mars_rover::terrain::TerrainFmu>(),
            model_description_dated::<mars_rover::terrain::TerrainFmu>(Some(1_234_567_890)),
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
