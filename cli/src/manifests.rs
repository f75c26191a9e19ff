//! The lines `info` prints for the manifests a header carries (the `objectID` string vector,
//! OpenEXR's `idManifest`).

use deepcut::exr::PartHeader;
use deepcut::ops::manifest_ids;

/// The objects of an objectID manifest, each once, in the order first listed; and how many
/// entries it has.
pub(crate) fn distinct_objects(h: &PartHeader) -> Option<(Vec<(String, u32)>, usize)> {
    let entries = h.object_id_manifest()?;
    let all = manifest_ids(&entries, "*");
    let mut seen = std::collections::HashSet::new();
    let n = all.len();
    let distinct = all.into_iter().filter(|e| seen.insert(e.clone())).collect();
    Some((distinct, n))
}

/// The lines `info` prints for a header's manifests: one per object, id then name (an
/// object listed several times, once).
pub(crate) fn manifest_text(h: &PartHeader) -> String {
    let mut s = String::new();
    if let Some((objects, entries)) = distinct_objects(h) {
        let repeated = if entries > objects.len() {
            format!(" ({entries} entries, {} repeated)", entries - objects.len())
        } else {
            String::new()
        };
        s += &format!(
            "    objects (objectID manifest): {}{repeated}\n",
            objects.len()
        );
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
