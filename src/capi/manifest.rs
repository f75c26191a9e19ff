//! The object manifests of a part from C: OpenEXR's `idManifest` (channel groups, components,
//! hash and encoding schemes, entries) and the `objectID` string vector, read from a file's
//! header, walked entry by entry or looked up by a name pattern.

use super::status::{guard, CResult, DeepcutStatus};
use super::{need, reference, slice, text, write};
use crate::error::Error;
use crate::exr::{read_part_headers, IdGroup, IdManifest, Storage};
use crate::ops::manifest_ids;
use std::ffi::{c_char, CString};

/// The manifests of one part: each `idManifest` group, then the `objectID` entries as one
/// more group (no channels, component `name`, hash scheme `none`, encoding `objectID`).
pub struct DeepcutManifest {
    manifest: IdManifest,
    /// Per group: channels and components joined by `,`, hash and encoding schemes.
    texts: Vec<[CString; 4]>,
    /// Per group, per entry: its names joined by `,`.
    entries: Vec<Vec<CString>>,
}

fn c(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

impl DeepcutManifest {
    fn new(mut manifest: IdManifest, object_ids: Option<Vec<String>>) -> DeepcutManifest {
        if let Some(entries) = object_ids {
            manifest.groups.push(IdGroup {
                channels: Vec::new(),
                components: vec!["name".into()],
                lifetime: 0,
                hash_scheme: "none".into(),
                encoding_scheme: "objectID".into(),
                entries: manifest_ids(&entries, "*")
                    .into_iter()
                    .map(|(name, id)| crate::exr::IdEntry {
                        id: u64::from(id),
                        names: vec![name],
                    })
                    .collect(),
            });
        }
        let texts = manifest
            .groups
            .iter()
            .map(|g| {
                [
                    c(&g.channels.join(",")),
                    c(&g.components.join(",")),
                    c(&g.hash_scheme),
                    c(&g.encoding_scheme),
                ]
            })
            .collect();
        let entries = manifest
            .groups
            .iter()
            .map(|g| g.entries.iter().map(|e| c(&e.text())).collect())
            .collect();
        DeepcutManifest {
            manifest,
            texts,
            entries,
        }
    }
}

/// One group of a manifest; its strings are owned by the manifest.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct DeepcutManifestGroup {
    /// The channels holding the ids, joined by `,` (one for `id`, two for `id2`).
    pub channels: *const c_char,
    /// What each entry's names are (`model`, `material`, ...), joined by `,`.
    pub components: *const c_char,
    /// How ids were made from names (`MurmurHash3_32`, ..., `none`).
    pub hash_scheme: *const c_char,
    /// `id`, `id2`, ..., or `objectID` for the string-vector manifest.
    pub encoding_scheme: *const c_char,
    /// 0 frame, 1 shot, 2 stable.
    pub lifetime: u32,
    /// Entries in the group.
    pub entry_count: usize,
}

/// Reads the manifests of one part of the file at `path` (chosen as `deepcut_read_exr`
/// chooses it) from its header; a part without any gives an empty manifest. An unreadable
/// `idManifest` is `DEEPCUT_STATUS_FORMAT`.
///
/// # Safety
/// `path` is NUL-terminated, `part_name` NULL or NUL-terminated; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_read(
    path: *const c_char,
    part_name: *const c_char,
    part_index: i64,
    out: *mut *mut DeepcutManifest,
) -> DeepcutStatus {
    guard(|| {
        need(out, "out")?;
        let path = unsafe { text(path, "path") }?;
        let headers = read_part_headers(path)?;
        let header = if !part_name.is_null() {
            let name = unsafe { text(part_name, "part_name") }?;
            headers.iter().find(|h| h.name.as_deref() == Some(name))
        } else if part_index >= 0 {
            headers.get(part_index as usize)
        } else {
            headers.iter().find(|h| h.storage != Storage::Flat)
        };
        let h = header.ok_or_else(|| Error::invalid_argument(format!("{path}: no such part")))?;
        let manifest = match h.id_manifest() {
            Some(m) => m?,
            None => IdManifest::default(),
        };
        let m = DeepcutManifest::new(manifest, h.object_id_manifest());
        unsafe { write(out, Box::into_raw(Box::new(m)), "out") }
    })
}

/// Frees a manifest; NULL is a no-op.
///
/// # Safety
/// `manifest` is NULL or a live manifest, not used afterwards.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_free(manifest: *mut DeepcutManifest) {
    if !manifest.is_null() {
        drop(unsafe { Box::from_raw(manifest) });
    }
}

/// The number of groups.
///
/// # Safety
/// `manifest` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_group_count(
    manifest: *const DeepcutManifest,
    out: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(manifest, "manifest") }?;
        unsafe { write(out, m.manifest.groups.len(), "out") }
    })
}

fn group_of(m: &DeepcutManifest, group: usize) -> CResult<&IdGroup> {
    m.manifest.groups.get(group).ok_or_else(|| {
        Error::invalid_argument(format!("group {group} of {}", m.manifest.groups.len())).into()
    })
}

/// Group `group`'s description (strings valid while the manifest lives).
///
/// # Safety
/// `manifest` is live; `out` is writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_group(
    manifest: *const DeepcutManifest,
    group: usize,
    out: *mut DeepcutManifestGroup,
) -> DeepcutStatus {
    guard(|| {
        let m = unsafe { reference(manifest, "manifest") }?;
        let g = group_of(m, group)?;
        let t = &m.texts[group];
        let value = DeepcutManifestGroup {
            channels: t[0].as_ptr(),
            components: t[1].as_ptr(),
            hash_scheme: t[2].as_ptr(),
            encoding_scheme: t[3].as_ptr(),
            lifetime: u32::from(g.lifetime),
            entry_count: g.entries.len(),
        };
        unsafe { write(out, value, "out") }
    })
}

/// Entry `entry` of group `group`: its id, and its names joined by `,` (valid while the
/// manifest lives).
///
/// # Safety
/// `manifest` is live; `id` and `names` are writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_entry(
    manifest: *const DeepcutManifest,
    group: usize,
    entry: usize,
    id: *mut u64,
    names: *mut *const c_char,
) -> DeepcutStatus {
    guard(|| {
        need(id, "id")?;
        need(names, "names")?;
        let m = unsafe { reference(manifest, "manifest") }?;
        let g = group_of(m, group)?;
        let e = g.entries.get(entry).ok_or_else(|| {
            Error::invalid_argument(format!("entry {entry} of {}", g.entries.len()))
        })?;
        unsafe { write(id, e.id, "id") }?;
        unsafe { write(names, m.entries[group][entry].as_ptr(), "names") }
    })
}

/// The ids of the entries, over the groups listing `channel` (NULL: every group), whose
/// names (joined by `,`, or any one of them) match `pattern` (`*` any run of characters):
/// the first `capacity` go to `ids` (may be NULL when `capacity` is 0), and how many there
/// are in all to `*count`.
///
/// # Safety
/// `manifest` is live; strings NUL-terminated; `ids` holds `capacity` values; `count` is
/// writable.
#[no_mangle]
pub unsafe extern "C" fn deepcut_manifest_lookup(
    manifest: *const DeepcutManifest,
    channel: *const c_char,
    pattern: *const c_char,
    ids: *mut u64,
    capacity: usize,
    count: *mut usize,
) -> DeepcutStatus {
    guard(|| {
        need(count, "count")?;
        let m = unsafe { reference(manifest, "manifest") }?;
        let pattern = unsafe { text(pattern, "pattern") }?;
        let channel = match channel.is_null() {
            true => None,
            false => Some(unsafe { text(channel, "channel") }?),
        };
        let found: Vec<u64> = m
            .manifest
            .matching(channel, pattern)
            .map(|e| e.id)
            .collect();
        if capacity > 0 {
            let _ = unsafe { slice(ids as *const u64, capacity, "ids") }?;
            let n = capacity.min(found.len());
            // SAFETY: `ids` holds `capacity` values (checked non-NULL above).
            unsafe { std::ptr::copy_nonoverlapping(found.as_ptr(), ids, n) };
        }
        unsafe { write(count, found.len(), "count") }
    })
}
