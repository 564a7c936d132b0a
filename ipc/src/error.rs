//! [`MessageError`]: why a message (or a name, or a pose) was refused.

/// Why a message, a name or a geometric conversion was refused.
///
/// Location convention: `field` is the dotted path of the offending field inside the message
/// (`"objects.pose.rotation"`), `index` the index of the element it belongs to in the message's
/// bounded array (`objects[index]`, `args[index]`), or `0` for a field outside any array. For a
/// field nested in two arrays (`actions[a].args[k]`) the index is flattened row-major:
/// `a * MAX_ARGS + k`. Errors from [`Name::as_str`](crate::name::Name::as_str) and
/// [`Text::as_str`](crate::name::Text::as_str), which do not know where the name sits, carry
/// `field: "name"` / `"text"` and `index: 0`; the `validate` methods fill in the real location.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MessageError {
    /// The peer was built for another domain (or another robot's program).
    #[error("fingerprint {found:#018x} is not this domain's {expected:#018x}")]
    WrongFingerprint {
        /// This process' domain fingerprint.
        expected: u64,
        /// What the message carried.
        found: u64,
    },
    /// A floating-point field is NaN or infinite.
    #[error("{field}[{index}] is NaN or infinite")]
    NotFinite {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
    },
    /// A rotation quaternion is not of unit length (tolerance 1e-6 on the norm).
    #[error("{field}[{index}] is not a unit quaternion (norm {norm})")]
    NotUnitQuaternion {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
        /// Its norm.
        norm: f64,
    },
    /// A size that must be `>= 0` is negative.
    #[error("{field}[{index}] is negative")]
    Negative {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
    },
    /// A scale factor that must be `> 0` is not.
    #[error("{field} must be positive, got {value}")]
    NotPositive {
        /// The parameter.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A count field (`n_objects`, `n_args`, `n_actions`) exceeds its array's bound.
    #[error("{field}[{index}] = {count} exceeds the bound {max}")]
    TooMany {
        /// The count field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
        /// What it said.
        count: u64,
        /// The bound (see [`crate::limits`]).
        max: usize,
    },
    /// An index field (feedback's `action`) is past the end of what it indexes.
    #[error("{field} = {value} is not below {len}")]
    IndexOutOfRange {
        /// The field.
        field: &'static str,
        /// What it said.
        value: u64,
        /// The bound.
        len: u64,
    },
    /// An enumeration field (`frame`, `op`, `kind`, `state`, `has_placement`) has an unknown
    /// value.
    #[error("{field}[{index}] = {value} is not a known value")]
    BadEnum {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
        /// What it said.
        value: u32,
    },
    /// [`Name::new`](crate::name::Name::new) got more than [`NAME_LEN`](crate::limits::NAME_LEN)
    /// bytes.
    #[error("name {name:?} is {len} bytes long, more than {max}")]
    NameTooLong {
        /// The first bytes of the name (lossy), for the message.
        name: String,
        /// Its length in bytes.
        len: usize,
        /// The bound.
        max: usize,
    },
    /// [`Name::new`](crate::name::Name::new) got a string with a NUL byte, which would end the
    /// name early.
    #[error("name {name:?} contains a NUL byte at {at}")]
    NameHasNul {
        /// The name (lossy).
        name: String,
        /// Byte offset of the NUL.
        at: usize,
    },
    /// A name that must be given is empty (all zero bytes).
    #[error("{field}[{index}] is empty")]
    EmptyName {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
    },
    /// A name or text is not UTF-8.
    #[error("{field}[{index}] is not UTF-8")]
    NotUtf8 {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
    },
    /// A name or text has non-zero bytes after its first zero byte.
    #[error("{field}[{index}] has non-zero bytes after its end")]
    NotZeroPadded {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
    },
    /// Two elements of the same array share a name (objects of one observation).
    #[error("{field}[{index}] repeats the name of an earlier element")]
    DuplicateName {
        /// The field.
        field: &'static str,
        /// The later element.
        index: usize,
    },
    /// A `[lo, hi]` pair (time bounds, rectangle sides) has `lo > hi`.
    #[error("{field}[{index}]: lower bound {lo} exceeds upper bound {hi}")]
    BadInterval {
        /// The field.
        field: &'static str,
        /// The element it belongs to.
        index: usize,
        /// Lower end.
        lo: i64,
        /// Upper end.
        hi: i64,
    },
    /// A coordinate does not fit the domain's integer units (beyond ±2^53).
    #[error("{field}: {value:.3e} does not fit the domain's integer units")]
    Unrepresentable {
        /// The quantity.
        field: &'static str,
        /// Its value in domain units.
        value: f64,
    },
}

impl MessageError {
    /// The same error, placed at `field[index]` (for errors of name/text decoding, which do not
    /// know where they sit). Other errors are returned unchanged.
    pub fn at(self, field: &'static str, index: usize) -> Self {
        match self {
            MessageError::NotUtf8 { .. } => MessageError::NotUtf8 { field, index },
            MessageError::NotZeroPadded { .. } => MessageError::NotZeroPadded { field, index },
            MessageError::EmptyName { .. } => MessageError::EmptyName { field, index },
            other => other,
        }
    }
}
