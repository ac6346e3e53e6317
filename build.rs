//! Generates the MuJoCo 2.2 bindings with bindgen and compiles the C shim
//! that turns `mju_error` into a recoverable error (see `src/mujoco/shim.c`).

use std::env;
use std::path::{Path, PathBuf};

const INSTALL_HINT: &str = "apt-get install -y libmujoco-dev libclang-dev";

fn find_header() -> Option<PathBuf> {
    let mut dirs: Vec<PathBuf> = Vec::new();
    if let Ok(dir) = env::var("MUJOCO_INCLUDE_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    dirs.push(PathBuf::from("/usr/include"));
    dirs.push(PathBuf::from("/usr/local/include"));
    dirs.into_iter()
        .find(|d| d.join("mujoco").join("mujoco.h").is_file())
}

fn main() {
    println!("cargo:rerun-if-changed=src/mujoco/shim.c");
    println!("cargo:rerun-if-changed=src/mujoco/shim.h");
    println!("cargo:rerun-if-changed=src/mujoco/articulated.c");
    println!("cargo:rerun-if-changed=src/mujoco/articulated.h");
    println!("cargo:rerun-if-changed=src/mujoco/islands.c");
    println!("cargo:rerun-if-env-changed=MUJOCO_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=MUJOCO_LIB_DIR");

    let Some(include_dir) = find_header() else {
        eprintln!(
            "error: <mujoco/mujoco.h> not found (MuJoCo 2.2 headers). Install them: {INSTALL_HINT}"
        );
        std::process::exit(1);
    };

    if let Ok(lib_dir) = env::var("MUJOCO_LIB_DIR") {
        println!("cargo:rustc-link-search=native={lib_dir}");
    }
    println!("cargo:rustc-link-lib=dylib=mujoco");

    cc::Build::new()
        .file("src/mujoco/shim.c")
        .file("src/mujoco/articulated.c")
        .file("src/mujoco/islands.c")
        .include(&include_dir)
        .flag_if_supported("-Wall")
        .opt_level(2)
        .compile("ccmj_shim");

    let out = PathBuf::from(env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let bindings = bindgen::Builder::default()
        .header(Path::new("src/mujoco/shim.h").to_string_lossy())
        .clang_arg(format!("-I{}", include_dir.display()))
        .allowlist_function("mj_.*")
        .allowlist_function("mju_.*")
        .allowlist_function("ccmj_.*")
        .allowlist_type("mj.*")
        .allowlist_var("mjVERSION_HEADER")
        .allowlist_var("mjNWARNING")
        .rustified_enum("mjt.*")
        .derive_default(false)
        .layout_tests(false)
        .generate_comments(false)
        .generate();
    let bindings = match bindings {
        Ok(b) => b,
        Err(e) => {
            eprintln!("error: bindgen failed on <mujoco/mujoco.h>: {e}. Install: {INSTALL_HINT}");
            std::process::exit(1);
        }
    };
    bindings
        .write_to_file(out.join("mujoco_bindings.rs"))
        .expect("OUT_DIR is writable");
}
