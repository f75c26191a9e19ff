//! PLY files of points read back (binary little-endian, as deepcut writes them): the header's
//! properties and each vertex's values, for the tests to check what a viewer would read.

/// One vertex: position, linear colour, alpha, 8-bit colour, ids.
#[derive(Clone, Debug, PartialEq)]
pub struct Vertex {
    pub p: [f32; 3],
    pub rgb: [f32; 3],
    pub alpha: f32,
    pub rgb8: [u8; 3],
    pub ids: Vec<u32>,
}

/// The header's lines and the vertices of the PLY file at `path`; panics unless the file is
/// binary little-endian PLY with deepcut's vertex layout and exactly the bytes its header
/// announces.
pub fn read(path: &str) -> (Vec<String>, Vec<Vertex>) {
    let bytes = std::fs::read(path).unwrap();
    let end = b"end_header\n";
    let at = bytes
        .windows(end.len())
        .position(|w| w == end)
        .expect("a PLY header")
        + end.len();
    let header: Vec<String> = String::from_utf8(bytes[..at].to_vec())
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(header[0], "ply");
    assert_eq!(header[1], "format binary_little_endian 1.0");
    let count: usize = header
        .iter()
        .find_map(|l| l.strip_prefix("element vertex "))
        .expect("a vertex count")
        .trim()
        .parse()
        .unwrap();
    let properties: Vec<(&str, &str)> = header
        .iter()
        .filter_map(|l| l.strip_prefix("property "))
        .map(|l| l.split_once(' ').unwrap())
        .collect();
    let fixed = [
        ("float", "x"),
        ("float", "y"),
        ("float", "z"),
        ("float", "r"),
        ("float", "g"),
        ("float", "b"),
        ("float", "alpha"),
        ("uchar", "red"),
        ("uchar", "green"),
        ("uchar", "blue"),
    ];
    assert_eq!(&properties[..10], &fixed);
    assert!(properties[10..].iter().all(|(t, _)| *t == "uint"));
    let ids = properties.len() - 10;
    let size = 31 + 4 * ids;
    let body = &bytes[at..];
    assert_eq!(
        body.len(),
        count * size,
        "the body holds the vertices announced"
    );
    let f = |b: &[u8], k: usize| f32::from_le_bytes(b[4 * k..4 * k + 4].try_into().unwrap());
    let vertices = body
        .chunks_exact(size)
        .map(|v| Vertex {
            p: [f(v, 0), f(v, 1), f(v, 2)],
            rgb: [f(v, 3), f(v, 4), f(v, 5)],
            alpha: f(v, 6),
            rgb8: [v[28], v[29], v[30]],
            ids: (0..ids)
                .map(|k| u32::from_le_bytes(v[31 + 4 * k..35 + 4 * k].try_into().unwrap()))
                .collect(),
        })
        .collect();
    (header, vertices)
}
