//! The checked-in C header is what cbindgen makes of the sources today, and it compiles alone
//! as C99 and as C++17 with warnings as errors.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn generate() -> String {
    let config = cbindgen::Config::from_file(root().join("cbindgen.toml")).expect("cbindgen.toml");
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_crate(root())
        .with_config(config)
        .generate()
        .expect("cbindgen runs")
        .write(&mut out);
    String::from_utf8(out).expect("utf-8 header")
}

#[test]
fn header_is_current() {
    let path = root().join("include/deepcut.h");
    let fresh = generate();
    if std::env::var_os("DEEPCUT_BLESS").is_some() {
        std::fs::write(&path, &fresh).expect("write header");
    }
    let stored = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        stored == fresh,
        "include/deepcut.h is stale: run `DEEPCUT_BLESS=1 cargo test --test header`"
    );
}

#[test]
fn header_version_string_matches_the_package() {
    let stored = std::fs::read_to_string(root().join("include/deepcut.h")).unwrap();
    let want = format!(
        "#define DEEPCUT_VERSION_STRING \"{}\"",
        env!("CARGO_PKG_VERSION")
    );
    assert!(
        stored.contains(&want),
        "cbindgen.toml's version string is stale"
    );
}

fn compile(compiler: &Path, args: &[&str], source: &str, ext: &str) {
    let dir = std::env::temp_dir().join(format!("deepcut-header-{}-{ext}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("use.{ext}"));
    std::fs::write(&file, source).unwrap();
    let out = Command::new(compiler)
        .args(args)
        .arg("-I")
        .arg(root().join("include"))
        .arg("-fsyntax-only")
        .arg(&file)
        .output()
        .expect("compiler runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "{} {args:?} failed:\n{}",
        compiler.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Uses the header after X11's `typedef unsigned long Window;`, which a generic type name in
/// the header would collide with.
const USE: &str = "typedef unsigned long Window;\n#include \"deepcut.h\"\nint main(void) { DeepcutOptions o; return (int)deepcut_options_default(&o); }\n";

#[test]
fn header_compiles_as_c99_and_cxx17() {
    let strict = ["-Wall", "-Wextra", "-Wpedantic", "-Werror"];
    let c = cc::Build::new()
        .cargo_metadata(false)
        .opt_level(0)
        .target(env!("DEEPCUT_TARGET"))
        .host(env!("DEEPCUT_TARGET"))
        .get_compiler();
    let mut args = vec!["-std=c99"];
    args.extend(strict);
    compile(c.path(), &args, USE, "c");
    let cxx = cc::Build::new()
        .cargo_metadata(false)
        .cpp(true)
        .opt_level(0)
        .target(env!("DEEPCUT_TARGET"))
        .host(env!("DEEPCUT_TARGET"))
        .get_compiler();
    let mut args = vec!["-std=c++17"];
    args.extend(strict);
    compile(cxx.path(), &args, USE, "cpp");
}
