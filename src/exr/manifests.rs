//! The object manifests a header may carry, found and decoded: OpenEXR 3's `idManifest`
//! and the older `objectID` string vector (`NAME,ID` entries).

use super::header::{Attribute, PartHeader};
use super::id_manifest::{IdManifest, ID_MANIFEST_ATTRIBUTE, ID_MANIFEST_TYPE};
use crate::error::Result;

/// The attribute name of the `objectID` manifest.
pub const OBJECT_ID_ATTRIBUTE: &str = "objectID";

impl PartHeader {
    /// The `objectID` manifest (a string vector of `NAME,ID` entries), if the header has one.
    pub fn object_id_manifest(&self) -> Option<Vec<String>> {
        self.attributes
            .iter()
            .find(|a| a.name == OBJECT_ID_ATTRIBUTE && a.type_name == "stringvector")
            .and_then(string_vector)
    }

    /// The `idManifest` decoded, if the header has one (an error when it is unreadable).
    pub fn id_manifest(&self) -> Option<Result<IdManifest>> {
        self.attributes
            .iter()
            .find(|a| a.name == ID_MANIFEST_ATTRIBUTE && a.type_name == ID_MANIFEST_TYPE)
            .map(|a| IdManifest::from_attribute(&a.value))
    }
}

/// The entries of a string-vector attribute (each an int length, then that many bytes).
fn string_vector(a: &Attribute) -> Option<Vec<String>> {
    let mut v = &a.value[..];
    let mut out = Vec::new();
    while !v.is_empty() {
        let n = usize::try_from(i32::from_le_bytes(v.get(..4)?.try_into().ok()?)).ok()?;
        out.push(String::from_utf8_lossy(v.get(4..4 + n)?).into_owned());
        v = &v[4 + n..];
    }
    Some(out)
}
