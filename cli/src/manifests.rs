//! The lines `info` prints for the manifests a header carries (the `objectID` string vector,
//! OpenEXR's `idManifest`).

use deepcut::exr::PartHeader;
use deepcut::ops::manifest_ids;

/// The lines `info` prints for a header's manifests: one per object, id then name.
pub(crate) fn manifest_text(h: &PartHeader) -> String {
    let mut s = String::new();
    if let Some(entries) = h.object_id_manifest() {
        let objects = manifest_ids(&entries, "*");
        s += &format!("    objects (objectID manifest): {}\n", objects.len());
        for (name, id) in objects {
            s += &format!("      {id:>10}  {name}\n");
        }
    }
    match h.id_manifest() {
        None => {}
        Some(Err(e)) => s += &format!("    idManifest: unreadable ({e})\n"),
        Some(Ok(m)) => {
            for g in &m.groups {
                s += &format!(
                    "    objects (idManifest, channels {}; {}; hash {}, encoding {}, lifetime {}): {}\n",
                    g.channels.join(","),
                    g.components.join(","),
                    g.hash_scheme,
                    g.encoding_scheme,
                    match g.lifetime {
                        0 => "frame",
                        1 => "shot",
                        2 => "stable",
                        _ => "unknown",
                    },
                    g.entries.len()
                );
                for e in &g.entries {
                    s += &format!("      {:>10}  {}\n", e.id, e.text());
                }
            }
        }
    }
    s
}
