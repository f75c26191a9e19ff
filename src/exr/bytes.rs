//! Bounded little-endian reading from a byte slice: every read checks what is left, so a
//! truncated or lying file becomes a `Format` error instead of a panic.

use crate::error::{Error, ErrorKind, Result};

/// A `Format` error with `message`.
pub(crate) fn format_error(message: impl Into<String>) -> Error {
    Error::new(ErrorKind::Format, message)
}

/// A read position in a byte slice.
pub(crate) struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    pub(crate) fn new(bytes: &'a [u8], pos: usize) -> Self {
        Cursor { bytes, pos }
    }

    pub(crate) fn pos(&self) -> usize {
        self.pos
    }

    pub(crate) fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.pos)
    }

    /// The next `len` bytes, or an error naming `what` when the file ends first.
    pub(crate) fn take(&mut self, len: usize, what: &str) -> Result<&'a [u8]> {
        if len > self.remaining() {
            return Err(format_error(format!(
                "file ends inside {what} (needs {len} bytes at offset {}, {} left)",
                self.pos,
                self.remaining()
            )));
        }
        let s = &self.bytes[self.pos..self.pos + len];
        self.pos += len;
        Ok(s)
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N, what)?);
        Ok(a)
    }

    pub(crate) fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.array::<1>(what)?[0])
    }

    pub(crate) fn i32(&mut self, what: &str) -> Result<i32> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn u32(&mut self, what: &str) -> Result<u32> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn u64(&mut self, what: &str) -> Result<u64> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    pub(crate) fn f32(&mut self, what: &str) -> Result<f32> {
        Ok(f32::from_le_bytes(self.array(what)?))
    }

    /// A NUL-terminated string of at most `max` bytes (the NUL not counted).
    pub(crate) fn cstr(&mut self, max: usize, what: &str) -> Result<&'a [u8]> {
        let rest = &self.bytes[self.pos.min(self.bytes.len())..];
        let limit = rest.len().min(max + 1);
        match rest[..limit].iter().position(|&b| b == 0) {
            Some(n) => {
                let s = &rest[..n];
                self.pos += n + 1;
                Ok(s)
            }
            None => Err(format_error(format!(
                "{what} at offset {} is not a NUL-terminated string of at most {max} bytes",
                self.pos
            ))),
        }
    }
}

/// Appends the little-endian bytes of each value.
pub(crate) fn put_i32(out: &mut Vec<u8>, v: i32) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub(crate) fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}

pub(crate) fn put_f32(out: &mut Vec<u8>, v: f32) {
    out.extend_from_slice(&v.to_le_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_are_bounded() {
        let b = [1u8, 0, 0, 0, b'a', b'b', 0, 7];
        let mut c = Cursor::new(&b, 0);
        assert_eq!(c.i32("x").unwrap(), 1);
        assert_eq!(c.cstr(31, "name").unwrap(), b"ab");
        assert!(c.u32("y").is_err());
        assert_eq!(c.u8("z").unwrap(), 7);
        assert!(Cursor::new(b"abc", 0).cstr(31, "name").is_err());
        assert!(Cursor::new(b"abcd\0", 0).cstr(3, "name").is_err());
    }
}
