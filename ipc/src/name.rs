//! Fixed-size, zero-padded UTF-8 strings: [`Name`] for identifiers and [`Text`] for free text.

use core::fmt;

use iceoryx2::prelude::ZeroCopySend;

use crate::error::MessageError;
use crate::limits::NAME_LEN;

/// Decodes zero-padded UTF-8: the bytes up to the first zero must be UTF-8, all bytes after it
/// must be zero.
fn decode<'a>(bytes: &'a [u8], field: &'static str) -> Result<&'a str, MessageError> {
    let end = bytes.iter().position(|&b| b == 0).unwrap_or(bytes.len());
    if bytes[end..].iter().any(|&b| b != 0) {
        return Err(MessageError::NotZeroPadded { field, index: 0 });
    }
    core::str::from_utf8(&bytes[..end]).map_err(|_| MessageError::NotUtf8 { field, index: 0 })
}

/// A short identifier (object, concept, predicate, operator, support): at most
/// [`NAME_LEN`] bytes of UTF-8, zero-padded. A name of exactly `NAME_LEN` bytes has no
/// terminating zero. The all-zero name is the empty name.
#[repr(C)]
#[derive(
    Clone, Copy, Default, PartialEq, Eq, Hash, ZeroCopySend, bytemuck::Pod, bytemuck::Zeroable,
)]
#[type_name("spatula_Name_v1")]
pub struct Name(pub [u8; NAME_LEN]);

const _: () = assert!(core::mem::size_of::<Name>() == NAME_LEN);
const _: () = assert!(core::mem::align_of::<Name>() == 1);

impl Name {
    /// The empty name (all zero bytes).
    pub const EMPTY: Name = Name([0; NAME_LEN]);

    /// `s` as a name.
    ///
    /// # Errors
    /// [`MessageError::NameTooLong`] past [`NAME_LEN`] bytes, [`MessageError::NameHasNul`] if
    /// `s` contains a NUL byte (it would end the name early).
    pub fn new(s: &str) -> Result<Name, MessageError> {
        let bytes = s.as_bytes();
        if bytes.len() > NAME_LEN {
            let mut cut = NAME_LEN;
            while !s.is_char_boundary(cut) {
                cut -= 1;
            }
            return Err(MessageError::NameTooLong {
                name: format!("{}…", &s[..cut]),
                len: bytes.len(),
                max: NAME_LEN,
            });
        }
        if let Some(at) = bytes.iter().position(|&b| b == 0) {
            return Err(MessageError::NameHasNul {
                name: s.escape_debug().to_string(),
                at,
            });
        }
        let mut out = [0u8; NAME_LEN];
        out[..bytes.len()].copy_from_slice(bytes);
        Ok(Name(out))
    }

    /// The name as text.
    ///
    /// # Errors
    /// [`MessageError::NotZeroPadded`] if a non-zero byte follows the first zero byte,
    /// [`MessageError::NotUtf8`] if the bytes are not UTF-8 (both with `field: "name"`,
    /// `index: 0`; see [`MessageError::at`]).
    pub fn as_str(&self) -> Result<&str, MessageError> {
        decode(&self.0, "name")
    }

    /// Whether this is the empty name (first byte zero).
    pub fn is_empty(&self) -> bool {
        self.0[0] == 0
    }

    /// Checks the name for use at `field[index]`: decodable and, if `required`, non-empty.
    pub(crate) fn check(
        &self,
        field: &'static str,
        index: usize,
        required: bool,
    ) -> Result<(), MessageError> {
        self.as_str().map_err(|e| e.at(field, index))?;
        if required && self.is_empty() {
            return Err(MessageError::EmptyName { field, index });
        }
        Ok(())
    }
}

impl TryFrom<&str> for Name {
    type Error = MessageError;
    fn try_from(s: &str) -> Result<Name, MessageError> {
        Name::new(s)
    }
}

impl fmt::Debug for Name {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_str() {
            Ok(s) => write!(f, "Name({s:?})"),
            Err(_) => write!(f, "Name(invalid {:02x?})", self.0),
        }
    }
}

impl fmt::Display for Name {
    /// The name, or its bytes' lossy decoding if it is not valid.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_str() {
            Ok(s) => f.write_str(s),
            Err(_) => {
                let end = self.0.iter().position(|&b| b == 0).unwrap_or(NAME_LEN);
                write!(f, "{}", String::from_utf8_lossy(&self.0[..end]))
            }
        }
    }
}

/// Free text of at most `N` bytes of UTF-8, zero-padded, truncated on write at a character
/// boundary (used for [`PlannerStatus::last_reason`](crate::planner_status::PlannerStatus)).
#[repr(C)]
#[derive(Clone, Copy, PartialEq, Eq, Hash, ZeroCopySend)]
#[type_name("spatula_Text_v1")]
pub struct Text<const N: usize>(pub [u8; N]);

// SAFETY: `Text<N>` is `repr(C)` around a single `[u8; N]`: no padding, every bit pattern is
// valid, all zeros is valid. (bytemuck's derive does not accept const generics.)
unsafe impl<const N: usize> bytemuck::Zeroable for Text<N> {}
// SAFETY: as above; `[u8; N]` is `Pod` and `Text<N>` is `Copy + 'static`.
unsafe impl<const N: usize> bytemuck::Pod for Text<N> {}

impl<const N: usize> Default for Text<N> {
    fn default() -> Self {
        Text([0; N])
    }
}

impl<const N: usize> Text<N> {
    /// `s` as text: everything up to the first NUL, truncated to at most `N` bytes at a
    /// character boundary. Never fails.
    pub fn new(s: &str) -> Self {
        let s = s.split('\0').next().unwrap_or("");
        let mut cut = s.len().min(N);
        while !s.is_char_boundary(cut) {
            cut -= 1;
        }
        let mut out = [0u8; N];
        out[..cut].copy_from_slice(&s.as_bytes()[..cut]);
        Text(out)
    }

    /// The text.
    ///
    /// # Errors
    /// As [`Name::as_str`], with `field: "text"`.
    pub fn as_str(&self) -> Result<&str, MessageError> {
        decode(&self.0, "text")
    }

    /// Whether the text is empty.
    pub fn is_empty(&self) -> bool {
        N == 0 || self.0[0] == 0
    }
}

impl<const N: usize> fmt::Debug for Text<N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.as_str() {
            Ok(s) => write!(f, "Text({s:?})"),
            Err(_) => write!(f, "Text(invalid {:02x?})", &self.0[..]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn name_round_trip_and_bounds() {
        let n = Name::new("fork1").unwrap();
        assert_eq!(n.as_str().unwrap(), "fork1");
        assert_eq!(&n.0[..6], b"fork1\0");
        let full = "a".repeat(NAME_LEN);
        assert_eq!(Name::new(&full).unwrap().as_str().unwrap(), full);
        let long = "b".repeat(NAME_LEN + 1);
        assert!(matches!(
            Name::new(&long),
            Err(MessageError::NameTooLong {
                len: 33,
                max: 32,
                ..
            })
        ));
        assert!(matches!(
            Name::new("a\0b"),
            Err(MessageError::NameHasNul { at: 1, .. })
        ));
        assert!(Name::new("").unwrap().is_empty());
        assert_eq!(Name::new("tablé").unwrap().as_str().unwrap(), "tablé");
        // 31 ASCII + a 2-byte char = 33 bytes: refused, and the message cuts at a char boundary
        let s = format!("{}é", "x".repeat(31));
        assert!(matches!(
            Name::new(&s),
            Err(MessageError::NameTooLong { len: 33, .. })
        ));
    }

    #[test]
    fn name_decoding_faults() {
        let mut n = Name::new("cup").unwrap();
        n.0[5] = b'x';
        assert_eq!(
            n.as_str(),
            Err(MessageError::NotZeroPadded {
                field: "name",
                index: 0
            })
        );
        let mut n = Name::EMPTY;
        n.0[0] = 0xff;
        assert_eq!(
            n.as_str(),
            Err(MessageError::NotUtf8 {
                field: "name",
                index: 0
            })
        );
        assert_eq!(format!("{}", Name::new("mug").unwrap()), "mug");
        assert_eq!(format!("{:?}", Name::new("mug").unwrap()), "Name(\"mug\")");
    }

    #[test]
    fn text_truncates_at_char_boundary() {
        let t = Text::<4>::new("abcdef");
        assert_eq!(t.as_str().unwrap(), "abcd");
        // "abé" is 4 bytes, "abéz" 5: cut after é
        assert_eq!(Text::<4>::new("abéz").as_str().unwrap(), "abé");
        // "abcé": é would straddle the end: cut before it
        assert_eq!(Text::<4>::new("abcé").as_str().unwrap(), "abc");
        assert_eq!(Text::<4>::new("a\0bc").as_str().unwrap(), "a");
        assert!(Text::<4>::new("").is_empty());
        let mut t = Text::<4>::new("ab");
        t.0[3] = 1;
        assert_eq!(
            t.as_str(),
            Err(MessageError::NotZeroPadded {
                field: "text",
                index: 0
            })
        );
    }
}
