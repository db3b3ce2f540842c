//! Mitsuba 3 cross-check: every scene in `tests/scenes/` rendered by dynadog must match the
//! Mitsuba 3.9.1 (`scalar_rgb`) reference in `tests/reference/` up to noise.
//!
//! For each scene: load it with `$spp` set, render it twice with two seeds, read the two
//! independent reference halves (`<scene>.a.exr`, `<scene>.b.exr`, written by
//! `tests/reference/render_references.py`) and run the three tests of [`common::stats`]:
//! 8x8 block means against a Bonferroni z bound, whole-image means within 1%, and the MSE
//! against what noise explains (at most 1.6x). See `tests/common/stats.rs` for the details.
//!
//! Run (optimised; the test profile has opt-level 3):
//!
//! ```text
//! cargo test --test mitsuba_crosscheck -- --show-output          # all scenes, with figures
//! cargo test --test mitsuba_crosscheck cbox -- --show-output     # scenes matching "cbox"
//! cargo test --test mitsuba_crosscheck stats                     # only the stats unit tests
//! ```
//!
//! Environment:
//! - `DYNADOG_XCHECK_SPP_SCALE=0.25` multiplies every scene's spp (quick runs; the test stays
//!   valid at any spp since the noise is measured, it only gets less sensitive).
//! - `DYNADOG_XCHECK_OUT=dir` writes, per scene, `<scene>.dynadog1.exr`, `.dynadog2.exr` (the
//!   two renders), `.dynadog.exr` (their mean), `.reference.exr` and `.z.exr` (per-pixel
//!   (dynadog - reference) / sigma, sigma pooled over 5x5 pixels) for inspection.
//!
//! Every scene's one-line summary is also appended to
//! `$CARGO_TARGET_TMPDIR/mitsuba_crosscheck.log`.
//!
//! The whole suite takes about 1.5 minutes on 2 idle cores. The statistics were calibrated on
//! real renders with `tests/reference/calibrate.py` and the ignored test
//! `calibrate_with_external_renders`: Mitsuba renders at this suite's spp pass on every scene
//! (max block z < 2.5, MSE ratios 0.5-1.1), and 22 one-semantic mutants (3% light, 1 degree
//! envmap rotation, max_depth 4 for 3, ggx/beckmann, flipped uvs, nearest/bilinear, box/gaussian,
//! fov_axis, near_clip, hide_emitters, one-/two-sided, ior, alpha, ...) all fail.

mod common;

use common::stats::{self, RgbImage, Thresholds};
use dynadog::film::FilmImage;
use dynadog::output::exr::{read_exr, write_exr};
use dynadog::render::{RenderOptions, render};
use dynadog::scene::{LoadOptions, load_file};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

fn tests_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

fn spp_scale() -> f64 {
    std::env::var("DYNADOG_XCHECK_SPP_SCALE")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| *s > 0.0)
        .unwrap_or(1.0)
}

fn rgb_of(img: &FilmImage, what: &str) -> RgbImage {
    let get = |name: &str| {
        img.channel(name).unwrap_or_else(|| panic!("{what}: no channel {name} (channels: {:?})", img.names))
    };
    RgbImage::from_f32(img.width as usize, img.height as usize, get("R"), get("G"), get("B"))
}

fn film_of(img: &RgbImage) -> FilmImage {
    FilmImage {
        width: img.width as u32,
        height: img.height as u32,
        names: vec!["R".into(), "G".into(), "B".into()],
        planes: img.planes.iter().map(|p| p.iter().map(|&v| v as f32).collect()).collect(),
    }
}

fn read_reference(scene: &str, half: &str) -> RgbImage {
    let path = tests_dir().join("reference").join(format!("{scene}.{half}.exr"));
    if !path.exists() {
        panic!(
            "{}: missing; render the references with `.venv/bin/python tests/reference/render_references.py --only {scene}`",
            path.display()
        );
    }
    let img = read_exr(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
    rgb_of(&img, &path.display().to_string())
}

fn log_line(line: &str) {
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("mitsuba_crosscheck.log");
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(path) {
        let _ = writeln!(f, "{line}");
    }
}

/// Writes the inspection images of one scene when `DYNADOG_XCHECK_OUT` is set: both dynadog
/// renders, their mean, the reference (mean of its halves) and a z map, (dynadog - reference)
/// per pixel over the standard deviation that noise explains there (pooled over a 5x5
/// neighbourhood, plus the tests' 0.2% floor). |z| of a few is noise; a coherent region of
/// |z| > 4 is a real difference.
fn write_debug(scene: &str, d: [&RgbImage; 2], r: [&RgbImage; 2]) {
    let Some(dir) = std::env::var_os("DYNADOG_XCHECK_OUT") else { return };
    let dir = PathBuf::from(dir);
    let _ = std::fs::create_dir_all(&dir);
    let m = RgbImage::average(d[0], d[1]);
    let rr = RgbImage::average(r[0], r[1]);
    let (w, h) = (m.width, m.height);
    let mut z = RgbImage::new(w, h);
    for c in 0..3 {
        let var: Vec<f64> = (0..w * h)
            .map(|i| {
                0.25 * (d[0].planes[c][i] - d[1].planes[c][i]).powi(2)
                    + 0.25 * (r[0].planes[c][i] - r[1].planes[c][i]).powi(2)
            })
            .collect();
        for y in 0..h {
            for x in 0..w {
                let (mut s, mut n) = (0.0, 0.0);
                for yy in y.saturating_sub(2)..(y + 3).min(h) {
                    for xx in x.saturating_sub(2)..(x + 3).min(w) {
                        s += var[yy * w + xx];
                        n += 1.0;
                    }
                }
                let i = y * w + x;
                let sd = (s / n + (0.002 * rr.planes[c][i]).powi(2) + 1e-12).sqrt();
                z.planes[c][i] = (m.planes[c][i] - rr.planes[c][i]) / sd;
            }
        }
    }
    for (suffix, img) in [("dynadog1", d[0]), ("dynadog2", d[1]), ("dynadog", &m), ("reference", &rr), ("z", &z)] {
        let path = dir.join(format!("{scene}.{suffix}.exr"));
        if let Err(e) = write_exr(&film_of(img), &path) {
            eprintln!("{scene}: could not write {}: {e}", path.display());
        }
    }
}

/// Renders `scene` twice at `spp` and compares with the Mitsuba reference.
fn crosscheck(scene: &str, index: u64, spp: u32) {
    let spp = ((spp as f64 * spp_scale()).round() as u32).max(1);
    let path = tests_dir().join("scenes").join(format!("{scene}.xml"));
    let r = [read_reference(scene, "a"), read_reference(scene, "b")];

    let t0 = Instant::now();
    let opts = LoadOptions { params: vec![("spp".into(), spp.to_string())] };
    let loaded = load_file(&path, &opts).unwrap_or_else(|e| panic!("{scene}: loading failed: {e}"));
    let load_time = t0.elapsed().as_secs_f64();

    // Far apart, so that even a sampler deriving streams from seed + pixel index keeps the two
    // renders independent.
    let seeds = [0x5eed_0000 + index, 0x7777_0000_0000 + index];
    let t1 = Instant::now();
    let d = seeds.map(|seed| {
        let img = render(&loaded, &RenderOptions { spp: Some(spp), seed: Some(seed), ..Default::default() })
            .unwrap_or_else(|e| panic!("{scene}: rendering failed: {e}"));
        rgb_of(&img, scene)
    });
    let render_time = t1.elapsed().as_secs_f64();
    assert_eq!(
        (d[0].width, d[0].height),
        (r[0].width, r[0].height),
        "{scene}: dynadog renders {}x{}, the reference is {}x{}",
        d[0].width,
        d[0].height,
        r[0].width,
        r[0].height
    );

    write_debug(scene, [&d[0], &d[1]], [&r[0], &r[1]]);
    let report = stats::compare(&d[0], &d[1], &r[0], &r[1], &Thresholds::default());
    let line = format!("{scene:18} {} spp x2 ({:.1} s load, {:.1} s render): {}", spp, load_time, render_time, report);
    println!("{line}");
    log_line(&line);
    assert!(report.passed(), "{scene} does not match Mitsuba: {}", report.failures.join("; "));
}

/// One `#[test]` per scene: `name: spp` (per render; each scene is rendered twice). The spp
/// are chosen so the whole suite renders in about 1.5 minutes on 2 cores while the comparison
/// still sees a 3% brightness change or a filter change (see tests/reference/calibrate.py,
/// whose TEST_SPP must stay equal to these).
macro_rules! scenes {
    ($($name:ident: $spp:expr),* $(,)?) => {
        const SCENES: &[&str] = &[$(stringify!($name)),*];
        $(
            #[test]
            fn $name() {
                let index = SCENES.iter().position(|s| *s == stringify!($name)).unwrap() as u64;
                crosscheck(stringify!($name), index, $spp);
            }
        )*
    };
}

scenes! {
    cbox: 512,
    cbox_depth3: 512,
    clip_hide: 512,
    direct_delta: 512,
    envmap_direct: 256,
    envmap_spheres: 256,
    filter_box: 512,
    filter_gauss_wide: 512,
    glass: 512,
    mesh_normals: 512,
    mesh_uv: 512,
    plastics: 384,
    textures_jpg_exr: 512,
    textures_png: 512,
    twosided: 512,
}

/// The scene list here, the scene files and the reference script must agree.
#[test]
fn every_scene_has_a_test_and_references() {
    let dir = tests_dir().join("scenes");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".xml")).map(str::to_string))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = SCENES.iter().map(|s| s.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "tests/scenes/*.xml and the scenes! list differ");
    let script = std::fs::read_to_string(tests_dir().join("reference").join("render_references.py")).unwrap();
    for s in SCENES {
        assert!(script.contains(&format!("\"{s}\":")), "{s} is missing from render_references.py");
        for half in ["a", "b"] {
            let p = tests_dir().join("reference").join(format!("{s}.{half}.exr"));
            assert!(p.exists(), "{} missing", p.display());
        }
    }
}

/// Reads R, G, B of any EXR with the `image` crate (independent of dynadog's reader).
fn read_rgb_with_image_crate(path: &Path) -> RgbImage {
    let img = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).into_rgb32f();
    let (w, h) = (img.width() as usize, img.height() as usize);
    let mut out = RgbImage::new(w, h);
    for (i, p) in img.pixels().enumerate() {
        for c in 0..3 {
            out.planes[c][i] = p.0[c] as f64;
        }
    }
    out
}

/// Calibration of the statistics on real renders (ignored by default; needs
/// `DYNADOG_XCHECK_CANDIDATES=dir` as written by `tests/reference/calibrate.py`): every pair
/// `dir/<label>/<scene>.c1.exr, .c2.exr` listed in `dir/expect.txt` must pass or fail as
/// listed. With Mitsuba renders as candidates, "null" pairs show the false-alarm rate on real
/// noise and the mutants show which semantic mistakes each scene catches.
#[test]
#[ignore]
fn calibrate_with_external_renders() {
    let Some(dir) = std::env::var_os("DYNADOG_XCHECK_CANDIDATES").map(PathBuf::from) else {
        panic!("set DYNADOG_XCHECK_CANDIDATES to a directory written by tests/reference/calibrate.py");
    };
    let expect = std::fs::read_to_string(dir.join("expect.txt")).expect("expect.txt");
    let mut wrong = Vec::new();
    for line in expect.lines().filter(|l| !l.trim().is_empty()) {
        let parts: Vec<&str> = line.split_whitespace().collect();
        let [label, scene, want] = parts[..] else { panic!("bad line {line:?}") };
        let c = ["c1", "c2"].map(|k| read_rgb_with_image_crate(&dir.join(label).join(format!("{scene}.{k}.exr"))));
        let r = ["a", "b"]
            .map(|h| read_rgb_with_image_crate(&tests_dir().join("reference").join(format!("{scene}.{h}.exr"))));
        let rep = stats::compare(&c[0], &c[1], &r[0], &r[1], &Thresholds::default());
        let ok = rep.passed() == (want == "pass");
        println!("{} {label:22} {scene:18} expect {want}: {rep}", if ok { "  ok " } else { "WRONG" });
        if !ok {
            wrong.push(format!("{label}/{scene}"));
        }
    }
    assert!(wrong.is_empty(), "unexpected outcomes: {wrong:?}");
}
