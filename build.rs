//! Compiles the C++ facades in cpp/ and links OMPL 1.5 and MuJoCo 2.2.2 from
//! Debian 12 (libompl-dev, libmujoco-dev, libegl-dev). See README "Set-up".

fn main() {
    let ompl_include = "/usr/include/ompl-1.5";
    let eigen_include = "/usr/include/eigen3";
    for (header, package) in [
        (format!("{ompl_include}/ompl/config.h"), "libompl-dev"),
        (format!("{eigen_include}/Eigen/Core"), "libeigen3-dev"),
        ("/usr/include/mujoco/mujoco.h".to_string(), "libmujoco-dev"),
        ("/usr/include/EGL/egl.h".to_string(), "libegl-dev"),
    ] {
        if !std::path::Path::new(&header).exists() {
            println!(
                "cargo::error={header} is missing: install the Debian package {package} \
                 (see README, Set-up)"
            );
            return;
        }
    }

    cxx_build::bridges(["src/motion/ffi.rs", "src/sim/ffi.rs"])
        .file("cpp/ompl_bridge.cc")
        .file("cpp/mujoco_bridge.cc")
        .file("cpp/pad_contacts.cc")
        .include("cpp")
        .include(ompl_include)
        .include(eigen_include)
        .flag_if_supported("-std=c++17")
        // libompl is built with NDEBUG: Eigen templates we instantiate must match
        // its own (otherwise the linker may mix debug and release instantiations).
        .define("NDEBUG", None)
        .flag_if_supported("-Wno-deprecated-declarations")
        .flag_if_supported("-Wno-unused-parameter")
        .compile("kumitate_native");

    // `pkg-config --libs ompl` on Debian 12 names paths that do not exist: link by name.
    println!("cargo:rustc-link-lib=ompl");
    println!("cargo:rustc-link-lib=mujoco");
    println!("cargo:rustc-link-lib=EGL");
    for file in [
        "cpp/ompl_bridge.h",
        "cpp/ompl_bridge.cc",
        "cpp/mujoco_bridge.h",
        "cpp/mujoco_bridge.cc",
        "cpp/pad_contacts.h",
        "cpp/pad_contacts.cc",
        "src/motion/ffi.rs",
        "src/sim/ffi.rs",
    ] {
        println!("cargo:rerun-if-changed={file}");
    }
}
