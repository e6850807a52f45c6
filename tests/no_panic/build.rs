//! A freestanding binary: no C start files (the crate defines `_start` on Linux), but the C
//! library for `memcpy`/`memset` (which `core` calls and does not define on Linux targets).
fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-link-arg-bins=-nostartfiles");
        println!("cargo:rustc-link-arg-bins=-lc");
    }
}
