//! Records the code the binary was built from, so a stress sweep's records name it
//! (`stress-report` refuses to merge different versions): `CLEARANCE_COMMIT` from the
//! environment if set (a build without `.git`, e.g. in a container), else
//! `git describe --always --dirty` (a `-dirty` suffix for uncommitted changes), else
//! `unknown`. Also sets `cfg(browser)` when the headless browser of the page's tests is
//! there (`CHROMIUM`, else Debian's `/usr/bin/chromium`), so that `cargo test` runs those
//! tests where it can and counts them as ignored where it cannot. With the feature
//! `mujoco`, the folder of the MuJoCo library (`MUJOCO_DYNAMIC_LINK_DIR`, as
//! scripts/mujoco-setup.sh exports it) becomes the binaries' rpath, so they run without
//! `LD_LIBRARY_PATH`.

fn main() {
    println!("cargo:rerun-if-env-changed=CLEARANCE_COMMIT");
    println!("cargo:rerun-if-changed=.git/HEAD");
    println!("cargo:rerun-if-changed=.git/refs/heads");
    println!("cargo:rerun-if-changed=.git/index");
    println!("cargo:rerun-if-changed=src");
    let commit = std::env::var("CLEARANCE_COMMIT").ok().unwrap_or_else(|| {
        std::process::Command::new("git")
            .args(["describe", "--always", "--dirty", "--abbrev=12"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
            .unwrap_or_else(|| "unknown".into())
    });
    println!("cargo:rustc-env=CLEARANCE_COMMIT={commit}");

    println!("cargo::rustc-check-cfg=cfg(browser)");
    println!("cargo:rerun-if-env-changed=CHROMIUM");
    // installing or removing a package changes the folder, so the check runs again
    println!("cargo:rerun-if-changed=/usr/bin");
    let browser = std::env::var_os("CHROMIUM").unwrap_or_else(|| "/usr/bin/chromium".into());
    if std::path::Path::new(&browser).is_file() {
        println!("cargo:rustc-cfg=browser");
    }

    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if std::env::var_os("CARGO_FEATURE_MUJOCO").is_some()
        && let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR")
    {
        println!("cargo:rustc-link-arg=-Wl,-rpath,{dir}");
    }
}
