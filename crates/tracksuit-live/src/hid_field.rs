//! [`Field`]: where one number sits in a HID report (byte offset, [`FieldType`], [`Endian`])
//! and the scale that turns it into metres or a quaternion component; reading it never panics
//! on a short or garbled report.

/// How a field's bytes encode its number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldType {
    /// Signed 16-bit integer (`i16`).
    I16,
    /// Unsigned 16-bit integer (`u16`).
    U16,
    /// Signed 32-bit integer (`i32`).
    I32,
    /// Unsigned 32-bit integer (`u32`).
    U32,
    /// IEEE 754 single precision (`f32`).
    F32,
    /// IEEE 754 half precision (`f16`).
    F16,
}

/// Byte order of a multi-byte field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Endian {
    /// Least significant byte first (`le`), what USB HID devices usually send.
    #[default]
    Little,
    /// Most significant byte first (`be`).
    Big,
}

/// One number in a report: `value = decoded * scale`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Field {
    /// Byte offset from the start of the report as read (byte 0 is the report id when the
    /// device numbers its reports).
    pub offset: usize,
    /// How the bytes encode the number.
    pub kind: FieldType,
    /// Byte order.
    pub endian: Endian,
    /// Multiplier to metres (positions) or to a unit quaternion's components (rotations).
    pub scale: f64,
}

impl FieldType {
    /// The names a profile uses, and the types they stand for.
    pub const NAMED: [(&'static str, FieldType); 6] = [
        ("i16", FieldType::I16),
        ("u16", FieldType::U16),
        ("i32", FieldType::I32),
        ("u32", FieldType::U32),
        ("f32", FieldType::F32),
        ("f16", FieldType::F16),
    ];

    /// The type called `name` (one of [`FieldType::NAMED`]).
    pub fn from_name(name: &str) -> Option<FieldType> {
        FieldType::NAMED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, kind)| *kind)
    }

    /// Size in bytes.
    pub fn size(self) -> usize {
        match self {
            FieldType::I16 | FieldType::U16 | FieldType::F16 => 2,
            FieldType::I32 | FieldType::U32 | FieldType::F32 => 4,
        }
    }

    /// Whether it is an integer type (which needs a scale to mean anything).
    pub fn is_integer(self) -> bool {
        !matches!(self, FieldType::F32 | FieldType::F16)
    }

    /// The number `bytes` (exactly [`FieldType::size`] of them) encode; `None` for another count.
    pub fn decode(self, bytes: &[u8], endian: Endian) -> Option<f64> {
        if self.size() == 2 {
            let raw: [u8; 2] = bytes.try_into().ok()?;
            let bits = match endian {
                Endian::Little => u16::from_le_bytes(raw),
                Endian::Big => u16::from_be_bytes(raw),
            };
            return Some(self.decode_16(bits));
        }
        let raw: [u8; 4] = bytes.try_into().ok()?;
        let bits = match endian {
            Endian::Little => u32::from_le_bytes(raw),
            Endian::Big => u32::from_be_bytes(raw),
        };
        Some(self.decode_32(bits))
    }

    fn decode_16(self, bits: u16) -> f64 {
        match self {
            FieldType::I16 => f64::from(bits.cast_signed()),
            FieldType::F16 => f16_to_f64(bits),
            _ => f64::from(bits),
        }
    }

    fn decode_32(self, bits: u32) -> f64 {
        match self {
            FieldType::I32 => f64::from(bits.cast_signed()),
            FieldType::F32 => f64::from(f32::from_bits(bits)),
            _ => f64::from(bits),
        }
    }
}

impl Endian {
    /// `"le"` or `"be"`.
    pub fn from_name(name: &str) -> Option<Endian> {
        match name {
            "le" => Some(Endian::Little),
            "be" => Some(Endian::Big),
            _ => None,
        }
    }
}

impl Field {
    /// The byte just past the field.
    pub fn end(&self) -> usize {
        self.offset.saturating_add(self.kind.size())
    }

    /// The field's scaled value in `report`; `None` when the report is too short for it.
    pub fn read(&self, report: &[u8]) -> Option<f64> {
        let bytes = report.get(self.offset..self.end())?;
        Some(self.kind.decode(bytes, self.endian)? * self.scale)
    }
}

/// An IEEE 754 half-precision number's value (subnormals, infinities and NaN included).
fn f16_to_f64(bits: u16) -> f64 {
    let sign = if bits & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = i32::from((bits >> 10) & 0x1f);
    let fraction = f64::from(bits & 0x3ff);
    match exponent {
        0 => sign * fraction * 2f64.powi(-24),
        31 if fraction == 0.0 => sign * f64::INFINITY,
        31 => f64::NAN,
        e => sign * (1.0 + fraction / 1024.0) * 2f64.powi(e - 15),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_decode_in_both_byte_orders() {
        let bytes = [0xff, 0x7f];
        assert_eq!(FieldType::I16.decode(&bytes, Endian::Little), Some(32767.0));
        assert_eq!(FieldType::I16.decode(&bytes, Endian::Big), Some(-129.0));
        assert_eq!(FieldType::U16.decode(&bytes, Endian::Big), Some(65407.0));
        let four = [0x00, 0x00, 0x80, 0xbf];
        assert_eq!(FieldType::F32.decode(&four, Endian::Little), Some(-1.0));
        assert_eq!(
            FieldType::I32.decode(&[0xff, 0xff, 0xff, 0xfe], Endian::Big),
            Some(-2.0)
        );
        assert_eq!(
            FieldType::U32.decode(&[0xff, 0xff, 0xff, 0xff], Endian::Little),
            Some(4_294_967_295.0)
        );
        assert_eq!(FieldType::I16.decode(&four, Endian::Little), None);
    }

    /// Half-precision values from the IEEE 754 tables: 1.0 = 0x3c00, -2.0 = 0xc000,
    /// 0.5 = 0x3800, the smallest subnormal 0x0001 = 2^-24, infinity 0x7c00, NaN 0x7e00.
    #[test]
    fn half_precision_decodes_normals_subnormals_and_specials() {
        assert_eq!(f16_to_f64(0x3c00), 1.0);
        assert_eq!(f16_to_f64(0xc000), -2.0);
        assert_eq!(f16_to_f64(0x3800), 0.5);
        assert_eq!(f16_to_f64(0x0001), 2f64.powi(-24));
        assert_eq!(f16_to_f64(0x7c00), f64::INFINITY);
        assert!(f16_to_f64(0x7e00).is_nan());
        assert_eq!(
            FieldType::F16.decode(&[0x00, 0x3c], Endian::Little),
            Some(1.0)
        );
    }

    #[test]
    fn a_field_past_the_end_of_the_report_reads_none() {
        let field = Field {
            offset: usize::MAX - 1,
            kind: FieldType::I32,
            endian: Endian::Little,
            scale: 1.0,
        };
        assert_eq!(field.read(&[0; 8]), None);
        let field = Field { offset: 6, ..field };
        assert_eq!(field.read(&[0; 8]), None);
        let field = Field { offset: 4, ..field };
        assert_eq!(field.read(&[0, 0, 0, 0, 2, 0, 0, 0]), Some(2.0));
    }
}
