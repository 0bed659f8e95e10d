//! The string arguments: fmi2Instantiate's instanceName, fmuGUID and fmuResourceLocation,
//! and fmi2SetDebugLogging's categories, as any bytes (odd slashes, percent escapes, invalid
//! UTF-8, strings up to 64 KiB).
//!
//! Input (after the mode byte): flags, a repeat count, then NUL-separated strings: name,
//! GUID, resource location, categories. Flags choose NULL for some, the right GUID (or the
//! right GUID with the fuzzed string after it), and logging.
//!
//! Properties: an instance exactly when the name is non-empty UTF-8 and the GUID is the
//! description's; otherwise one error message that names the argument. With logging on, the
//! instance reports the resource path that a reference decoding of the file URI (RFC 8089
//! forms, percent escapes) gives, or says why the location is unusable. Logging categories
//! are accepted exactly when each is one of the description's LogCategories.
//!
//! In FMI 3.0 (fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange) the same input gives
//! instanceName, instantiationToken and resourcePath, which FMI 3.0 passes as a plain path,
//! not a URI: the instance reports it as given, whatever its form, when it is non-empty UTF-8;
//! the categories are the FMI 3.0 description's.

use crate::fmi2::{Args, Callback, Component};
use crate::fmi3;
use crate::fsm::{Iface, Kind};
use crate::host::{Log, ERROR, OK};
use crate::instance::Instance;
use crate::{Bytes, Fmu, Harness};
use mars_rover::fmi2::ffi as f;
use mars_rover::fmi3::ffi as f3;
use std::ffi::{c_char, CStr, CString};

/// The target.
pub struct Target;

/// The path of a file URI, decoded independently of the FMU: "file:" then an optional
/// authority ("//" with an empty host or "localhost"), percent escapes decoded, UTF-8, leading
/// slashes of the four-slash form collapsed to one; None where the URI gives no path.
pub fn reference_path(uri: &str) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let rest = match rest.strip_prefix("//") {
        Some(r) => r.strip_prefix("localhost").unwrap_or(r),
        None => rest,
    };
    let mut out = vec![];
    let mut it = rest.bytes();
    while let Some(b) = it.next() {
        if b == b'%' {
            let hi = (it.next()? as char).to_digit(16)?;
            let lo = (it.next()? as char).to_digit(16)?;
            out.push((hi * 16 + lo) as u8);
        } else {
            out.push(b);
        }
    }
    let path = String::from_utf8(out).ok()?;
    // The four-slash form (file:////p) and its like: one leading slash.
    let path = match path.strip_prefix('/') {
        Some(p) => format!("/{}", p.trim_start_matches('/')),
        None => path,
    };
    (!path.is_empty()).then_some(path)
}

fn categories(xml: &str) -> Vec<String> {
    xml.split("<Category")
        .skip(1)
        .filter_map(|c| {
            let s = c.find("name=\"")? + 6;
            Some(c[s..s + c[s..].find('"')?].to_string())
        })
        .collect()
}

/// The strings of an input: flags, name, GUID (or token), resource location, categories.
struct Strings {
    flags: u8,
    name: CString,
    guid: CString,
    res: CString,
    cats: Vec<CString>,
}

/// Decodes an input for a model whose identity (GUID or instantiation token) is `identity`.
fn strings(data: &[u8], identity: &str) -> Strings {
    let mut r = Bytes(data);
    let flags = r.u8();
    let repeat = 1 + r.u8() as usize;
    let mut parts = r.rest().split(|&b| b == 0).map(|p| p.to_vec());
    let mut next = || parts.next().unwrap_or_default();
    let name = next();
    let guid_part = next();
    let mut res = next();
    // A long location: the fuzzed one repeated (up to 64 KiB).
    if flags & 0x40 != 0 {
        res = res.repeat(repeat.min(65536 / res.len().max(1)));
    }
    let cats: Vec<Vec<u8>> = std::iter::from_fn(|| parts.next()).take(8).collect();
    let guid: Vec<u8> = match flags & 3 {
        0 => guid_part.clone(),
        1 => [identity.as_bytes(), &guid_part].concat(),
        _ => identity.as_bytes().to_vec(),
    };
    let cs = |v: &[u8]| CString::new(v).unwrap();
    Strings {
        flags,
        name: cs(&name),
        guid: cs(&guid),
        res: cs(&res),
        cats: cats.iter().map(|c| cs(c)).collect(),
    }
}

/// The category pointers of an input (the first NULL with flag 0x80) and whether each is one
/// of `known`.
fn category_pointers(s: &Strings, known: &[String]) -> (Vec<*const c_char>, bool) {
    let mut ptrs: Vec<*const c_char> = s.cats.iter().map(|c| c.as_ptr()).collect();
    if s.flags & 0x80 != 0 && !ptrs.is_empty() {
        ptrs[0] = std::ptr::null();
    }
    let valid = ptrs.iter().all(|&p| {
        !p.is_null()
            && unsafe { CStr::from_ptr(p) }
                .to_str()
                .is_ok_and(|s| known.iter().any(|k| k == s))
    });
    (ptrs, valid)
}

/// Checks an instantiation's outcome: an instance exactly when the name is non-empty UTF-8
/// and the GUID is right (`guid_ok`); else one error message that names the first wrong
/// argument (`guid`: what the version calls the GUID), which is returned.
fn instantiated<C>(
    got: Result<C, Box<Log>>,
    name: Option<&CStr>,
    guid_ok: bool,
    guid: &str,
) -> Result<C, String> {
    let name_ok = name.is_some_and(|n| n.to_str().is_ok_and(|s| !s.is_empty()));
    match got {
        Err(log) => {
            let log = log.lock().unwrap();
            assert!(!(name_ok && guid_ok), "refused: {log:?}");
            assert_eq!(log.len(), 1, "{log:?}");
            let (status, cat, msg) = &log[0];
            assert_eq!((*status, cat.as_str()), (ERROR, "logStatusError"));
            let names = if !name_ok { "instanceName" } else { guid };
            assert!(msg.contains(names), "{msg}");
            Err(msg.clone())
        }
        Ok(c) => {
            assert!(name_ok && guid_ok, "an instance for invalid arguments");
            Ok(c)
        }
    }
}

/// Sets the input's logging categories, accepted exactly when each is one of `known` (else
/// refused, naming the function); the first category, where it is not NULL.
fn set_categories<C: Instance>(c: &C, s: &Strings, known: &[String]) -> Option<*const c_char> {
    let (ptrs, valid) = category_pointers(s, known);
    let got = c.set_debug_logging(true, &ptrs);
    assert_eq!(got, if valid { OK } else { ERROR }, "{}", c.last_message());
    c.assert_refusal_logged(&format!("{}SetDebugLogging", C::PREFIX), got);
    ptrs.first().copied().filter(|p| !p.is_null())
}

impl Harness for Target {
    fn run<M: Fmu>(kind: Kind, data: &[u8]) {
        let d = M::description();
        let s = strings(data, &d.guid);
        let flags = s.flags;
        let (name_c, guid_c, res_c) = (&s.name, &s.guid, &s.res);
        let logging = flags & 4 != 0;
        let args = Args {
            name: (flags & 8 == 0).then_some(name_c.as_c_str()),
            guid: (flags & 0x10 == 0).then_some(guid_c.as_c_str()),
            resources: (flags & 0x20 == 0).then_some(res_c.as_c_str()),
            fmu_type: kind.fmi_type(),
            callbacks: Callback::Logger,
            logging,
        };
        let guid_ok = args.guid.is_some_and(|g| g.to_bytes() == d.guid.as_bytes());
        let got = Component::<M>::instantiate(&args);
        let Ok(c) = instantiated(got, args.name, guid_ok, "GUID") else {
            return;
        };
        if logging {
            let log = c.log.lock().unwrap();
            let msg = &log.first().expect("the instantiation traced").2;
            let uri = args.resources.map(|r| r.to_str());
            match uri {
                Some(Ok(u)) if !u.is_empty() => match reference_path(u) {
                    // The log shows an interior NUL as \0.
                    Some(p) => assert_eq!(
                        msg,
                        &format!("fmi2Instantiate: resources at {}", p.replace('\0', "\\0"))
                    ),
                    None => assert!(
                        msg.contains("(ignored: the model needs no resources)"),
                        "{msg}"
                    ),
                },
                Some(Err(_)) => assert!(
                    msg.contains("resourceLocation is not UTF-8 (ignored"),
                    "{msg}"
                ),
                _ => assert!(msg.contains("no resourceLocation"), "{msg}"),
            }
        }
        // Logging categories: each must be one of the description's.
        // (The same categories for both models: read once.)
        let known = crate::per_model::<(), _>(|| {
            categories(include_str!("../../modelDescription/modelDescription.xml"))
        });
        // No String variables: a String set or get of any reference is refused, naming it.
        if let Some(first) = set_categories(&c, &s, known) {
            assert_eq!(c.reset(), OK);
            let vr = [u32::from_le_bytes([flags, 0, 0, 0])];
            let got = unsafe { f::set_string::<M>(c.c, vr.as_ptr(), 1, &first) };
            assert_eq!(got, ERROR);
            assert!(c.last_message().contains("no String variables"));
        }
    }

    fn run3<M: Fmu>(kind: Kind, data: &[u8]) {
        Target::fmi3::<M>(kind, data)
    }
}

impl Target {
    /// The FMI 3.0 run of an input: see the module documentation.
    fn fmi3<M: Fmu>(kind: Kind, data: &[u8]) {
        let d = M::description3();
        let s = strings(data, &d.guid);
        let flags = s.flags;
        let iface = match kind {
            Kind::ModelExchange => Iface::ModelExchange,
            Kind::CoSimulation => Iface::CoSimulation { event_mode: false },
        };
        let function = match iface {
            Iface::ModelExchange => "fmi3InstantiateModelExchange",
            Iface::CoSimulation { .. } => "fmi3InstantiateCoSimulation",
        };
        let logging = flags & 4 != 0;
        let args = fmi3::Args {
            name: (flags & 8 == 0).then_some(s.name.as_c_str()),
            token: (flags & 0x10 == 0).then_some(s.guid.as_c_str()),
            resources: (flags & 0x20 == 0).then_some(s.res.as_c_str()),
            iface,
            early_return: false,
            required: 0,
            logger: true,
            logging,
        };
        let token_ok = args
            .token
            .is_some_and(|g| g.to_bytes() == d.guid.as_bytes());
        let got = fmi3::Component::<M>::instantiate(&args);
        let c = match instantiated(got, args.name, token_ok, "instantiationToken") {
            Ok(c) => c,
            Err(msg) => {
                assert!(msg.starts_with(&format!("{function}: ")), "{msg}");
                return;
            }
        };
        if logging {
            // A plain path: reported as given (no URI decoding), or why it is unusable.
            let log = c.log.lock().unwrap();
            let msg = &log.first().expect("the instantiation traced").2;
            match args.resources.map(|r| r.to_str()) {
                Some(Ok(p)) if !p.is_empty() => {
                    assert_eq!(msg, &format!("{function}: resources at {p}"))
                }
                Some(Err(_)) => assert_eq!(
                    msg,
                    &format!(
                        "{function}: resourcePath is not UTF-8 (ignored: the model needs no resources)"
                    )
                ),
                _ => assert_eq!(
                    msg,
                    &format!("{function}: no resourcePath given (the model needs no resources)")
                ),
            }
        }
        let known = crate::per_model::<M, _>(|| categories(M::xml3()));
        // No String variables: a String set or get of any reference is refused, naming it.
        if let Some(first) = set_categories(&c, &s, known) {
            assert_eq!(c.reset(), OK);
            let vr = [u32::from_le_bytes([flags, 0, 0, 0])];
            let got = unsafe { f3::set_string::<M>(c.c, vr.as_ptr(), 1, &first, 1) };
            assert_eq!(got, ERROR);
            assert!(
                c.last_message().starts_with("fmi3SetString: ")
                    && c.last_message().contains("no String variables"),
                "{}",
                c.last_message()
            );
        }
    }
}
