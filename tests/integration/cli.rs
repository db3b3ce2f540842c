//! The command line end to end: a render writes an EXR with every channel and a PNG; a failure
//! exits with code 2, one line on stderr, and leaves no output behind.

use std::path::PathBuf;
use std::process::Command;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynadog-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn render_writes_all_channels_and_a_png() {
    let dir = temp_dir("ok");
    let (exr, png) = (dir.join("out.exr"), dir.join("out.png"));
    let out = Command::new(env!("CARGO_BIN_EXE_dynadog"))
        .args(["render", "scenes/studio.xml", "-o"])
        .arg(&exr)
        .arg("--png")
        .arg(&png)
        .args(["--spp", "2", "-D", "res_x=40", "-D", "res_y=25", "--quiet", "--tonemap", "aces"])
        .output()
        .unwrap();
    assert!(out.status.success(), "stderr: {}", String::from_utf8_lossy(&out.stderr));
    let img = dynadog::output::exr::read_exr(&exr).unwrap();
    assert_eq!((img.width, img.height), (40, 25));
    for ch in dynadog::film::image::CHANNELS {
        assert!(img.channel(ch).is_some(), "missing channel {ch}");
    }
    let a = img.channel("A").unwrap();
    assert!(a.iter().all(|&v| (0.0..=1.0 + 1e-6).contains(&v)));
    let decoded = image::open(&png).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (40, 25));
    // No temporary files are left beside the outputs.
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_missing_scene_fails_with_code_2_and_one_line() {
    let dir = temp_dir("missing");
    let exr = dir.join("out.exr");
    let out = Command::new(env!("CARGO_BIN_EXE_dynadog"))
        .args(["render", "no/such/scene.xml", "-o"])
        .arg(&exr)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("no/such/scene.xml"), "{err}");
    assert!(!exr.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_existing_output_survives_a_failed_render() {
    let dir = temp_dir("keep");
    let exr = dir.join("out.exr");
    std::fs::write(&exr, b"previous result").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_dynadog"))
        .args(["render", "scenes/studio.xml", "--spp", "0", "-o"])
        .arg(&exr)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read(&exr).unwrap(), b"previous result");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--backend` is checked before any work: an unknown name, or Embree in a build without it,
/// is one line and exit code 2.
#[test]
fn backend_flag_is_checked() {
    let dir = temp_dir("backend");
    let run = |backend: &str| {
        Command::new(env!("CARGO_BIN_EXE_dynadog"))
            .args(["render", "scenes/studio.xml", "-o"])
            .arg(dir.join("b.exr"))
            .args(["--spp", "1", "-D", "res_x=8", "-D", "res_y=8", "--quiet", "--backend", backend])
            .output()
            .unwrap()
    };
    let out = run("optix");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--backend must be obvhs or embree"));
    let out = run("embree");
    if cfg!(feature = "embree") {
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    } else {
        assert_eq!(out.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&out.stderr).contains("built without Embree"));
    }
    assert!(run("obvhs").status.success());
    std::fs::remove_dir_all(&dir).ok();
}
