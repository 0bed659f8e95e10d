//! Byte encoding of FMU states: a little-endian writer and a bounds-checked reader, and the
//! framing (magic, format version, model identifier, GUID, length, checksum).

/// Appends little-endian values to a byte vector.
pub struct Writer<'a>(pub &'a mut Vec<u8>);

impl Writer<'_> {
    /// A float, bit for bit.
    pub fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// An unsigned 64-bit integer.
    pub fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// A signed 32-bit integer.
    pub fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    /// A byte.
    pub fn u8(&mut self, v: u8) {
        self.0.push(v);
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.0.extend_from_slice(v);
    }
    /// The same as [`Writer::bytes`] of what `write` appends, written in place: the length
    /// prefix is filled in afterwards (no buffer of its own, no copy).
    pub fn bytes_with(&mut self, write: impl FnOnce(&mut Vec<u8>)) {
        let at = self.0.len();
        self.u64(0);
        write(self.0);
        let len = (self.0.len() - at - 8) as u64;
        self.0[at..at + 8].copy_from_slice(&len.to_le_bytes());
    }
}

/// Reads what [`Writer`] wrote; every read checks the remaining length.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    /// A reader over `buf`.
    pub fn new(buf: &'a [u8]) -> Self {
        Reader { buf, pos: 0 }
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        if self.buf.len() - self.pos < n {
            return Err(self.truncated(n));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    // The message out of line: every read inlines the check, not the formatting.
    #[cold]
    #[inline(never)]
    fn truncated(&self, n: usize) -> String {
        format!("truncated at byte {} (needs {} more)", self.pos, n)
    }
    /// A float.
    pub fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        )))
    }
    /// An unsigned 64-bit integer.
    pub fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(
            self.take(8)?.try_into().expect("8 bytes"),
        ))
    }
    /// A signed 32-bit integer.
    pub fn i32(&mut self) -> Result<i32, String> {
        Ok(i32::from_le_bytes(
            self.take(4)?.try_into().expect("4 bytes"),
        ))
    }
    /// A byte.
    pub fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    /// A boolean byte (0 or 1).
    pub fn bool(&mut self) -> Result<bool, String> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("invalid boolean byte {b} at {}", self.pos - 1)),
        }
    }
    /// A length-prefixed byte string.
    pub fn bytes(&mut self) -> Result<&'a [u8], String> {
        let n = self.u64()?;
        let n = usize::try_from(n).map_err(|_| format!("length {n} too large"))?;
        self.take(n)
    }
    /// Fails unless everything was read.
    pub fn finish(&self) -> Result<(), String> {
        if self.pos == self.buf.len() {
            Ok(())
        } else {
            Err(format!(
                "{} unexpected trailing bytes",
                self.buf.len() - self.pos
            ))
        }
    }
}

/// FNV-1a, 64 bit: any change of a single byte changes the hash (each step is a bijection).
pub fn fnv1a64(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

const MAGIC: &[u8; 8] = b"FMI2STAT";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u64 = 2;

/// Frames a payload: magic, version, identifier, GUID, payload, checksum of all before it.
pub fn frame(model_identifier: &str, guid: &str, payload: &[u8]) -> Vec<u8> {
    frame_with(model_identifier, guid, payload.len(), |out| {
        out.extend_from_slice(payload)
    })
}

/// As [`frame`], with the payload written in place by `write` into the one buffer (no copy of
/// it); `capacity` is the payload size expected, so that the buffer is allocated once.
pub fn frame_with(
    model_identifier: &str,
    guid: &str,
    capacity: usize,
    write: impl FnOnce(&mut Vec<u8>),
) -> Vec<u8> {
    let mut out =
        Vec::with_capacity(MAGIC.len() + 40 + model_identifier.len() + guid.len() + capacity);
    out.extend_from_slice(MAGIC);
    let mut w = Writer(&mut out);
    w.u64(FORMAT_VERSION);
    w.bytes(model_identifier.as_bytes());
    w.bytes(guid.as_bytes());
    w.bytes_with(write);
    let sum = fnv1a64(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

/// Checks the framing and returns the payload, or says what is wrong with the buffer.
pub fn unframe<'a>(model_identifier: &str, guid: &str, buf: &'a [u8]) -> Result<&'a [u8], String> {
    if buf.len() < MAGIC.len() + 8 + 8 {
        return Err(format!(
            "{} bytes is too short for a serialized FMU state",
            buf.len()
        ));
    }
    if &buf[..8] != MAGIC {
        return Err("not a serialized FMU state of this FMU (bad magic)".into());
    }
    let (body, sum) = buf.split_at(buf.len() - 8);
    let mut r = Reader::new(&body[8..]);
    let version = r.u64()?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized with state format version {version}; this FMU reads version {FORMAT_VERSION}"
        ));
    }
    if fnv1a64(body) != u64::from_le_bytes(sum.try_into().expect("8 bytes")) {
        return Err("checksum mismatch: the buffer is truncated or corrupted".into());
    }
    let id = r.bytes()?;
    if id != model_identifier.as_bytes() {
        return Err(format!(
            "state of model '{}', not of {model_identifier}",
            String::from_utf8_lossy(id)
        ));
    }
    let g = r.bytes()?;
    if g != guid.as_bytes() {
        return Err(format!(
            "state of GUID {}, this FMU is {guid}",
            String::from_utf8_lossy(g)
        ));
    }
    let payload = r.bytes()?;
    r.finish()?;
    Ok(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_string_written_in_place_is_the_same_bytes() {
        let (mut a, mut b) = (vec![7u8], vec![7u8]);
        Writer(&mut a).bytes(b"nested payload");
        Writer(&mut b).bytes_with(|out| out.extend_from_slice(b"nested payload"));
        assert_eq!(a, b);
        let mut r = Reader::new(&b[1..]);
        assert_eq!(r.bytes().unwrap(), b"nested payload");
        // A payload written in place reads back whole, whatever the capacity guessed.
        for capacity in [0, 3, 1024] {
            let f = frame_with("M", "{g}", capacity, |out| {
                out.extend_from_slice(b"payload")
            });
            assert_eq!(unframe("M", "{g}", &f).unwrap(), b"payload");
        }
    }

    #[test]
    fn frames_round_trip_and_refuse_damage() {
        let f = frame("M", "{g}", b"payload");
        assert_eq!(unframe("M", "{g}", &f).unwrap(), b"payload");
        assert!(unframe("N", "{g}", &f).unwrap_err().contains("model 'M'"));
        assert!(unframe("M", "{h}", &f).unwrap_err().contains("GUID"));
        for i in 0..f.len() {
            let mut g = f.clone();
            g[i] ^= 0x10;
            assert!(unframe("M", "{g}", &g).is_err(), "flip at {i} accepted");
            assert!(
                unframe("M", "{g}", &f[..i]).is_err(),
                "truncation at {i} accepted"
            );
        }
        let mut future = f.clone();
        future[8] = 3;
        assert!(unframe("M", "{g}", &future)
            .unwrap_err()
            .contains("version 3"));
        // Version 1 (before the contact law's state) is refused with its reason.
        let mut old = f.clone();
        old[8] = 1;
        assert!(unframe("M", "{g}", &old)
            .unwrap_err()
            .contains("version 1; this FMU reads version 2"));
    }
}
