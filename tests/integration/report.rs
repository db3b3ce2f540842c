//! `dynadog report`: the statistics it shows are recomputed here from the dataset's files, the
//! page is self-contained and the same for any thread count, and bad input is one line.

use dynadog::report::collect::collect;
use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::common;
use common::exe;

fn scratch(name: &str) -> PathBuf {
    common::scratch("report", name)
}

/// A small dataset and a folder of two "real photos".
fn fixture(d: &Path) -> (PathBuf, PathBuf) {
    let cfg = d.join("c.toml");
    std::fs::write(&cfg, "seed = 21\nwidth = 120\nheight = 72\nspp = 2\nmax_depth = 2\n").unwrap();
    let ds = d.join("ds");
    let st = exe()
        .args(["generate", "--quiet", "--count", "5", "--config", cfg.to_str().unwrap(), "--out", ds.to_str().unwrap()])
        .status()
        .unwrap();
    assert!(st.success());
    let real = d.join("real");
    std::fs::create_dir_all(real.join("sub")).unwrap();
    image::RgbImage::from_fn(64, 48, |x, y| image::Rgb([(x * 4) as u8, (y * 5) as u8, 90]))
        .save(real.join("a.jpg"))
        .unwrap();
    image::RgbImage::from_fn(40, 40, |x, _| image::Rgb([200, 30, (x * 6) as u8])).save(real.join("sub/b.png")).unwrap();
    (ds, real)
}

fn report(args: &[&str]) -> (i32, String) {
    let out = exe().args(["report", "--quiet"]).args(args).output().unwrap();
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into())
}

#[test]
fn statistics_match_the_files_and_the_page_stands_alone() {
    let d = scratch("page");
    let (ds, real) = fixture(&d);
    // The statistics, against the label files and masks read here.
    let st = collect(&ds, false).unwrap();
    assert_eq!(st.count, 5);
    let mut visible = 0u64;
    let mut counted = 0u64;
    for (i, id) in st.ids.iter().enumerate() {
        let l: Value =
            serde_json::from_str(&std::fs::read_to_string(ds.join(format!("labels/{id:06}.json"))).unwrap()).unwrap();
        let b: Vec<f64> = l["bbox"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let size = (b[2] / 120.0).max(b[3] / 72.0);
        assert!((st.box_sizes[i] - size).abs() < 1e-12);
        assert!((st.centres[i].0 - (b[0] + b[2] / 2.0) / 120.0).abs() < 1e-12);
        let mask = image::open(ds.join(format!("masks/{id:06}.png"))).unwrap().into_luma8();
        let inside = mask.pixels().filter(|p| p.0[0] >= 128).count() as f64;
        assert!((st.mask_areas[i] - inside / (120.0 * 72.0)).abs() < 1e-12);
        for k in l["keypoints"]["stanford_extra"].as_array().unwrap() {
            counted += 1;
            visible += u64::from(k["visibility"] == 2);
        }
        assert!((st.root_depths[i] - l["d_root"].as_f64().unwrap()).abs() < 1e-12);
    }
    let (_, se) = st.visibility.iter().find(|(c, _)| c == "stanford_extra").unwrap();
    assert_eq!(se.len(), 24);
    assert_eq!(se.iter().map(|(_, c)| c[0]).sum::<u64>(), visible);
    assert_eq!(se.iter().map(|(_, c)| c.iter().sum::<u64>()).sum::<u64>(), counted);
    assert_eq!(st.colour.all.pixels(), 5 * 120 * 72);
    assert_eq!(st.dog_colour.pixels() + st.background_colour.pixels(), 5 * 120 * 72);
    assert_eq!(st.coverage["breed"].values().sum::<u64>(), 5);
    assert!(st.pixel_depths.iter().sum::<u64>() > 0);

    // The page, twice, with different thread counts: the same bytes.
    let (p1, p2) = (d.join("r1.html"), d.join("r2.html"));
    for (p, threads) in [(&p1, "1"), (&p2, "2")] {
        let (code, err) = report(&[
            ds.to_str().unwrap(),
            "--real",
            real.to_str().unwrap(),
            "--gallery",
            "4",
            "--threads",
            threads,
            "-o",
            p.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let page = std::fs::read_to_string(&p1).unwrap();
    assert_eq!(page, std::fs::read_to_string(&p2).unwrap(), "the page depends on the thread count");
    // Self-contained: no scripts, nothing fetched.
    assert!(!page.contains("<script"));
    for attr in ["src=\"http", "href=\"http", "url(http", "<link"] {
        assert!(!page.contains(attr), "the page refers outside itself: {attr}");
    }
    // Every section, every chart, the gallery (4 samples x 2 pictures) and 2 thumbnails.
    for id in ["summary", "placement", "masks", "keypoints", "coverage", "colour", "gallery"] {
        assert!(page.contains(&format!("id=\"{id}\"")), "no section {id}");
    }
    assert_eq!(page.matches("src=\"data:image/jpeg;base64,").count(), 4 * 2 + 2);
    // 3 placement, 2 silhouette/depth, 4 keypoint sets, 4 coverage, 3 channels + dog/background,
    // 5 per-image figures.
    assert_eq!(page.matches("<svg").count(), 3 + 2 + 4 + 4 + 4 + 5);
    assert!(page.contains("two-sample KS") && page.contains("JS divergence"));
    assert!(page.contains("(2 photos used of 2 found)"), "the real photos are counted");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn bad_input_is_one_line() {
    let d = scratch("bad");
    let (ds, real) = fixture(&d);
    let out = d.join("r.html");
    let o = out.to_str().unwrap();
    let (code, err) = report(&[d.join("nothing").to_str().unwrap(), "-o", o]);
    assert!(code == 2 && err.contains("nothing") && err.lines().count() == 1, "{err}");
    let (code, err) = report(&[real.to_str().unwrap(), "-o", o]);
    assert!(code == 2 && err.contains("not a dynadog dataset"), "{err}");
    let (code, err) = report(&[ds.to_str().unwrap(), "--real", d.join("nope").to_str().unwrap(), "-o", o]);
    assert!(code == 2 && err.contains("nope"), "{err}");
    let (code, err) = report(&[ds.to_str().unwrap(), "-o", d.join("no/such/dir/r.html").to_str().unwrap()]);
    assert!(code == 2 && err.contains("r.html"), "{err}");
    // A corrupt photo and a missing mask name their files; nothing is left at the output.
    std::fs::write(real.join("broken.jpg"), b"\xff\xd8\xffnot a jpeg").unwrap();
    let (code, err) = report(&[ds.to_str().unwrap(), "--real", real.to_str().unwrap(), "-o", o]);
    assert!(code == 2 && err.contains("broken.jpg") && err.lines().count() == 1, "{err}");
    std::fs::remove_file(ds.join("masks/000002.png")).unwrap();
    let (code, err) = report(&[ds.to_str().unwrap(), "-o", o]);
    assert!(code == 2 && err.contains("000002.png"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&d).ok();
}
