//! Tells the tests which target they were built for (the header test asks cc for its compiler).

fn main() {
    let target = std::env::var("TARGET").unwrap_or_default();
    println!("cargo:rustc-env=DEEPCUT_TARGET={target}");
    println!("cargo:rerun-if-changed=build.rs");
}
