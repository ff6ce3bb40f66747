//! Records how the binary was built, for the provenance of `feather report`.

fn main() {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let version = std::process::Command::new(&rustc)
        .arg("--version")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".to_string());
    let env = |key: &str| std::env::var(key).unwrap_or_default();
    let flags = env("CARGO_ENCODED_RUSTFLAGS").replace('\u{1f}', " ");
    println!("cargo:rustc-env=FEATHER_BUILD_RUSTC={version}");
    println!("cargo:rustc-env=FEATHER_BUILD_PROFILE={}", env("PROFILE"));
    println!("cargo:rustc-env=FEATHER_BUILD_OPT_LEVEL={}", env("OPT_LEVEL"));
    println!("cargo:rustc-env=FEATHER_BUILD_TARGET={}", env("TARGET"));
    println!("cargo:rustc-env=FEATHER_BUILD_RUSTFLAGS={flags}");
    println!("cargo:rerun-if-env-changed=CARGO_ENCODED_RUSTFLAGS");
    println!("cargo:rerun-if-changed=build.rs");
}
