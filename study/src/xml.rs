//! A small event walk over an XML text with quick-xml: each element's local name, attributes
//! and line, for the two readers of this crate (modelDescription.xml, OspSystemStructure.xml).

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// An opened element.
pub(crate) struct Element {
    /// The local name (without a namespace prefix).
    pub name: String,
    pub attrs: Vec<(String, String)>,
    /// 1-based line of the element's `<`.
    pub line: usize,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// What the walk reports.
pub(crate) enum Node<'a> {
    Open(&'a Element),
    /// The end of an element (also reported for an empty element, after its `Open`).
    Close(&'a str),
}

/// Line numbers of byte offsets.
pub(crate) struct Lines(Vec<usize>);

impl Lines {
    pub fn new(text: &str) -> Lines {
        Lines(
            text.bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        )
    }

    /// The 1-based line of a byte offset.
    pub fn line(&self, offset: usize) -> usize {
        self.0.partition_point(|&nl| nl < offset) + 1
    }
}

fn element(e: &BytesStart, line: usize) -> Result<Element, String> {
    let name = e.local_name().as_ref().to_string();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("line {line}: {err}"))?;
        let key = a.key.local_name().as_ref().to_string();
        let value = a
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| format!("line {line}: attribute {key}: {err}"))?
            .into_owned();
        attrs.push((key, value));
    }
    Ok(Element { name, attrs, line })
}

/// Walks the elements of `text` in document order. Errors are "line N: ...".
pub(crate) fn walk(
    text: &str,
    mut f: impl FnMut(Node<'_>) -> Result<(), String>,
) -> Result<(), String> {
    let lines = Lines::new(text);
    let mut reader = Reader::from_str(text);
    loop {
        let before = reader.buffer_position() as usize;
        // The event starts at the first '<' at or after `before` (text events come separately).
        let at = |before: usize| {
            text[before.min(text.len())..]
                .find('<')
                .map_or(before, |i| before + i)
        };
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                let el = element(&e, lines.line(at(before)))?;
                f(Node::Open(&el))?;
            }
            Ok(Event::Empty(e)) => {
                let el = element(&e, lines.line(at(before)))?;
                f(Node::Open(&el))?;
                f(Node::Close(&el.name))?;
            }
            Ok(Event::End(e)) => {
                let name = e.local_name().as_ref().to_string();
                f(Node::Close(&name))?;
            }
            Ok(Event::Eof) => return Ok(()),
            Ok(_) => {}
            Err(err) => {
                return Err(format!(
                    "line {}: {err}",
                    lines.line(reader.error_position() as usize)
                ))
            }
        }
    }
}
