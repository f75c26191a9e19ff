//! The values of header attributes, read from their bytes by their OpenEXR type: for
//! `deepcut info` and for programs that show a header. Types deepcut does not know are kept
//! as their size.

use super::header::Attribute;
use std::fmt;

/// An attribute's value, by its type.
#[derive(Clone, Debug, PartialEq)]
pub enum AttributeValue {
    /// `string`.
    Text(String),
    /// `stringvector` (the objectID manifest is one).
    Texts(Vec<String>),
    /// `int`.
    Int(i64),
    /// `float`, `double`.
    Float(f64),
    /// `v2i`, `v3i`, `box2i`, `rational`, `timecode`, `keycode`, `compression`,
    /// `lineOrder`, `envmap`, `deepImageState`: their numbers in order.
    Ints(Vec<i64>),
    /// `v2f`, `v3f`, `box2f`, `chromaticities`, `m33f`, `m44f`, `v2d`, `v3d`, `m33d`,
    /// `m44d`: their numbers in order.
    Floats(Vec<f64>),
    /// Any other type, or a value of the wrong size: only its size in bytes.
    Bytes(usize),
}

impl Attribute {
    /// The value, read by the attribute's type.
    pub fn value(&self) -> AttributeValue {
        let v = &self.value;
        let words = |n: usize| (v.len() == 4 * n).then(|| v.chunks_exact(4));
        let i32s = |n: usize| {
            words(n).map(|w| {
                w.map(|b| i64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])))
                    .collect::<Vec<_>>()
            })
        };
        let u32s = |n: usize| {
            words(n).map(|w| {
                w.map(|b| i64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
                    .collect::<Vec<_>>()
            })
        };
        let f32s = |n: usize| {
            words(n).map(|w| {
                w.map(|b| f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])))
                    .collect::<Vec<_>>()
            })
        };
        let f64s = |n: usize| {
            (v.len() == 8 * n).then(|| {
                v.chunks_exact(8)
                    .map(|b| f64::from_le_bytes(b.try_into().unwrap_or([0; 8])))
                    .collect::<Vec<_>>()
            })
        };
        let value = match self.type_name.as_str() {
            "string" => Some(AttributeValue::Text(
                String::from_utf8_lossy(v).into_owned(),
            )),
            "stringvector" => texts(v).map(AttributeValue::Texts),
            "int" => i32s(1).map(|x| AttributeValue::Int(x[0])),
            "float" => f32s(1).map(|x| AttributeValue::Float(x[0])),
            "double" => f64s(1).map(|x| AttributeValue::Float(x[0])),
            "v2i" => i32s(2).map(AttributeValue::Ints),
            "v3i" => i32s(3).map(AttributeValue::Ints),
            "box2i" => i32s(4).map(AttributeValue::Ints),
            "rational" if v.len() == 8 => {
                let n = i64::from(i32::from_le_bytes([v[0], v[1], v[2], v[3]]));
                let d = i64::from(u32::from_le_bytes([v[4], v[5], v[6], v[7]]));
                Some(AttributeValue::Ints(vec![n, d]))
            }
            "timecode" => u32s(2).map(AttributeValue::Ints),
            "keycode" => i32s(7).map(AttributeValue::Ints),
            "compression" | "lineOrder" | "envmap" | "deepImageState" if v.len() == 1 => {
                Some(AttributeValue::Ints(vec![i64::from(v[0])]))
            }
            "v2f" => f32s(2).map(AttributeValue::Floats),
            "v3f" => f32s(3).map(AttributeValue::Floats),
            "box2f" => f32s(4).map(AttributeValue::Floats),
            "chromaticities" => f32s(8).map(AttributeValue::Floats),
            "m33f" => f32s(9).map(AttributeValue::Floats),
            "m44f" => f32s(16).map(AttributeValue::Floats),
            "v2d" => f64s(2).map(AttributeValue::Floats),
            "v3d" => f64s(3).map(AttributeValue::Floats),
            "m33d" => f64s(9).map(AttributeValue::Floats),
            "m44d" => f64s(16).map(AttributeValue::Floats),
            _ => None,
        };
        value.unwrap_or(AttributeValue::Bytes(v.len()))
    }
}

/// A `stringvector`: strings, each after its length (i32).
fn texts(mut v: &[u8]) -> Option<Vec<String>> {
    let mut out = Vec::new();
    while !v.is_empty() {
        let n = usize::try_from(i32::from_le_bytes(v.get(..4)?.try_into().ok()?)).ok()?;
        let s = v.get(4..4 + n)?;
        out.push(String::from_utf8_lossy(s).into_owned());
        v = &v[4 + n..];
    }
    Some(out)
}

/// Text as `deepcut info` prints it: strings quoted, numbers separated by commas.
impl fmt::Display for AttributeValue {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        let list = |f: &mut fmt::Formatter, items: Vec<String>| write!(f, "{}", items.join(", "));
        match self {
            AttributeValue::Text(s) => write!(f, "{s:?}"),
            AttributeValue::Texts(v) => list(f, v.iter().map(|s| format!("{s:?}")).collect()),
            AttributeValue::Int(i) => write!(f, "{i}"),
            AttributeValue::Float(x) => write!(f, "{x}"),
            AttributeValue::Ints(v) => list(f, v.iter().map(|x| x.to_string()).collect()),
            AttributeValue::Floats(v) => list(f, v.iter().map(|x| x.to_string()).collect()),
            AttributeValue::Bytes(n) => write!(f, "({n} bytes)"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attr(ty: &str, value: Vec<u8>) -> AttributeValue {
        Attribute {
            name: "a".into(),
            type_name: ty.into(),
            value,
        }
        .value()
    }

    #[test]
    fn values_by_type() {
        assert_eq!(attr("string", b"left".to_vec()).to_string(), "\"left\"");
        assert_eq!(
            attr("int", 7i32.to_le_bytes().to_vec()),
            AttributeValue::Int(7)
        );
        let v2f: Vec<u8> = [1.5f32, -2.0]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        assert_eq!(attr("v2f", v2f).to_string(), "1.5, -2");
        let mut sv = Vec::new();
        for s in ["a", "bc"] {
            sv.extend((s.len() as i32).to_le_bytes());
            sv.extend(s.as_bytes());
        }
        assert_eq!(
            attr("stringvector", sv),
            AttributeValue::Texts(vec!["a".into(), "bc".into()])
        );
        assert_eq!(attr("int", vec![1, 2]), AttributeValue::Bytes(2));
        assert_eq!(attr("preview", vec![0; 9]), AttributeValue::Bytes(9));
    }
}
