//! Flat EXR files read back with the `exr` crate (an independent reader): each channel's name
//! and values as f32, pixels row-major.

/// The pixels of a flat image as `names`' values in f64 (each channel must exist), row-major.
pub fn values<const N: usize>(f: &deepcut::FlatImage, names: [&str; N]) -> Vec<[f64; N]> {
    let n = f.channel_names().len();
    let at = names.map(|c| f.channel_index(c).unwrap());
    f.data()
        .chunks_exact(n)
        .map(|p| at.map(|k| f64::from(p[k])))
        .collect()
}

/// The first flat part of `path`: its channels' names and values.
pub fn channels(path: &str) -> Vec<(String, Vec<f32>)> {
    let img = exr::prelude::read_first_flat_layer_from_file(path).expect("flat EXR reads");
    img.layer_data
        .channel_data
        .list
        .iter()
        .map(|c| {
            let v = (0..c.sample_data.len())
                .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
                .collect();
            (c.name.to_string(), v)
        })
        .collect()
}

/// [`channels`] with the values' bits, for comparing exactly.
pub fn bits(path: &str) -> Vec<(String, Vec<u32>)> {
    channels(path)
        .into_iter()
        .map(|(n, v)| (n, v.iter().map(|x| x.to_bits()).collect()))
        .collect()
}

/// Asserts that the file's channels hold `want`'s values bit for bit, channel by channel
/// (channels `want` lacks are skipped).
pub fn assert_holds(path: &str, want: &deepcut::FlatImage) {
    let n = want.channel_names().len();
    for (name, values) in channels(path) {
        let Some(k) = want.channel_index(&name) else {
            continue;
        };
        for (p, v) in values.iter().enumerate() {
            assert_eq!(
                v.to_bits(),
                want.data()[p * n + k].to_bits(),
                "{name} pixel {p}"
            );
        }
    }
}
