//! `dynadog eval`: the paper's thresholding and metrics against a straightforward reference
//! written here, on random heatmaps in every input format, plus the hand-made edge cases and
//! bad input.

use dynadog::eval::ground_truth::{Border, GtFormat, GtOptions};
use dynadog::eval::metrics::{Confusion, Truth};
use dynadog::eval::threshold::isodata;
use rand::{RngExt, SeedableRng};
use serde_json::Value;
use std::path::{Path, PathBuf};

use crate::common;
use common::exe;

fn scratch(name: &str) -> PathBuf {
    common::scratch("eval", name)
}

/// The reference threshold: Ranju et al.'s loop written the textbook way, on a histogram of
/// `levels` bins, stopping when T moves by less than 1e-12.
fn reference_threshold(values: &[f32], initial: f64) -> f64 {
    let mut t = initial;
    for _ in 0..10_000 {
        let hi: Vec<f64> = values.iter().map(|&v| v as f64).filter(|&v| v > t).collect();
        let lo: Vec<f64> = values.iter().map(|&v| v as f64).filter(|&v| v <= t).collect();
        if hi.is_empty() || lo.is_empty() {
            return t;
        }
        let next = (hi.iter().sum::<f64>() / hi.len() as f64 + lo.iter().sum::<f64>() / lo.len() as f64) / 2.0;
        if (next - t).abs() < 1e-12 {
            return next;
        }
        t = next;
    }
    panic!("reference did not converge")
}

/// The reference scores, from sets of pixel indices.
fn reference_scores(pred: &[bool], truth: &[bool]) -> [f64; 4] {
    let p: std::collections::HashSet<usize> = (0..pred.len()).filter(|&i| pred[i]).collect();
    let g: std::collections::HashSet<usize> = (0..truth.len()).filter(|&i| truth[i]).collect();
    let inter = p.intersection(&g).count() as f64;
    let union = p.union(&g).count() as f64;
    let (np, ng) = (p.len() as f64, g.len() as f64);
    let precision = if np == 0.0 { 1.0 } else { inter / np };
    let recall = if ng == 0.0 { 1.0 } else { inter / ng };
    let fb = |b: f64| {
        if np == 0.0 && ng == 0.0 {
            1.0
        } else if precision + recall == 0.0 {
            0.0
        } else {
            (1.0 + b * b) * precision * recall / (b * b * precision + recall)
        }
    };
    let iou = if union == 0.0 { 1.0 } else { inter / union };
    let agree = pred.iter().zip(truth).filter(|(a, b)| a == b).count() as f64;
    [iou, fb(1.0), fb(2.0), agree / pred.len() as f64]
}

/// A bimodal heatmap around a random blob, quantised to `levels`, and a ground-truth blob
/// that overlaps it partly.
fn random_case(rng: &mut rand_pcg::Pcg64, w: usize, h: usize, levels: u32) -> (Vec<f32>, Vec<bool>) {
    let (cx, cy, r) =
        (rng.random_range(0.0..w as f32), rng.random_range(0.0..h as f32), rng.random_range(1.0..w as f32 + 1.0));
    let (gx, gy, gr) =
        (cx + rng.random_range(-3.0..3.0), cy + rng.random_range(-3.0..3.0), r * rng.random_range(0.6..1.4));
    let (lo, hi) = (rng.random_range(0.0..0.5f32), rng.random_range(0.5..1.0f32));
    let mut heat = Vec::with_capacity(w * h);
    let mut truth = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let d = ((x as f32 - cx).powi(2) + (y as f32 - cy).powi(2)).sqrt();
            let base = if d < r { hi } else { lo };
            let v = (base + rng.random_range(-0.2..0.2f32)).clamp(0.0, 1.0);
            heat.push((v * (levels - 1) as f32).round() / (levels - 1) as f32);
            truth.push(((x as f32 - gx).powi(2) + (y as f32 - gy).powi(2)).sqrt() < gr);
        }
    }
    (heat, truth)
}

#[test]
fn thresholds_and_scores_match_the_reference_on_random_cases() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    for case in 0..400 {
        let (w, h) = (rng.random_range(1..40usize), rng.random_range(1..30usize));
        let levels = [2u32, 17, 256, 65536][case % 4];
        let (heat, truth) = random_case(&mut rng, w, h, levels);
        let init = [0.7, 0.5, 0.3][case % 3];
        let th = isodata(&heat, init as f32);
        let want = reference_threshold(&heat, init as f32 as f64);
        assert!(th.converged);
        assert!((th.t as f64 - want).abs() < 1e-6, "case {case}: threshold {} vs reference {want}", th.t);
        let pred: Vec<bool> = heat.iter().map(|&v| v as f64 > want).collect();
        let ours: Vec<bool> = heat.iter().map(|&v| v > th.t).collect();
        assert_eq!(pred, ours, "case {case}: the binarisations differ");
        let t: Vec<Truth> = truth.iter().map(|&b| if b { Truth::Object } else { Truth::Background }).collect();
        let s = Confusion::count(&ours, &t).scores();
        let r = reference_scores(&pred, &truth);
        for (k, (a, b)) in [s.iou, s.dice, s.f2, s.accuracy].iter().zip(r).enumerate() {
            assert!((a - b).abs() < 1e-12, "case {case}: metric {k}: {a} vs reference {b}");
        }
    }
}

/// An NPY file (format 1.0) of `descr` and `shape` holding `data`.
fn npy_bytes(descr: &str, fortran: bool, shape: &str, data: &[u8]) -> Vec<u8> {
    let order = if fortran { "True" } else { "False" };
    let mut header = format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    out.extend(data);
    out
}

fn write_heatmap(dir: &Path, stem: &str, format: usize, w: usize, h: usize, v: &[f32]) {
    match format {
        0 => {
            let px: Vec<u8> = v.iter().map(|&x| (x * 255.0).round() as u8).collect();
            image::GrayImage::from_raw(w as u32, h as u32, px).unwrap().save(dir.join(format!("{stem}.png"))).unwrap();
        }
        1 => {
            let px: Vec<u16> = v.iter().map(|&x| (x * 65535.0).round() as u16).collect();
            image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w as u32, h as u32, px)
                .unwrap()
                .save(dir.join(format!("{stem}.png")))
                .unwrap();
        }
        2 => {
            let data: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
            std::fs::write(dir.join(format!("{stem}.npy")), npy_bytes("<f4", false, &format!("({h}, {w})"), &data))
                .unwrap();
        }
        _ => {
            let img = dynadog::film::FilmImage {
                width: w as u32,
                height: h as u32,
                names: vec!["Y".into()],
                planes: vec![v.to_vec()],
            };
            dynadog::output::exr::write_exr(&img, &dir.join(format!("{stem}.exr"))).unwrap();
        }
    }
}

/// What a heatmap file stores, read back the way the format defines it.
fn stored(format: usize, v: &[f32]) -> Vec<f32> {
    match format {
        0 => v.iter().map(|&x| (x * 255.0).round() / 255.0).collect(),
        1 => v.iter().map(|&x| (x * 65535.0).round() / 65535.0).collect(),
        _ => v.to_vec(),
    }
}

fn run_eval(args: &[&str]) -> (i32, String, String) {
    let out = exe().args(["eval", "--quiet"]).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Twelve images in four heatmap formats, with trimap ground truth: the command's JSON and CSV
/// against the reference computed here, for every border rule.
#[test]
fn command_matches_the_reference_in_every_format() {
    let d = scratch("formats");
    let (pred, gt) = (d.join("pred"), d.join("gt"));
    std::fs::create_dir_all(&pred).unwrap();
    std::fs::create_dir_all(&gt).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    let mut cases = Vec::new();
    for i in 0..12 {
        let (w, h) = (rng.random_range(8..48usize), rng.random_range(8..40usize));
        let (heat, truth) = random_case(&mut rng, w, h, 1 << 20);
        // Trimap: a border band of pixels whose right neighbour differs.
        let mut tri = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let edge = x + 1 < w && truth[y * w + x] != truth[y * w + x + 1];
                tri[y * w + x] = if edge {
                    3
                } else if truth[y * w + x] {
                    1
                } else {
                    2
                };
            }
        }
        let stem = format!("img_{i:02}");
        write_heatmap(&pred, &stem, i % 4, w, h, &heat);
        image::GrayImage::from_raw(w as u32, h as u32, tri.clone())
            .unwrap()
            .save(gt.join(format!("{stem}.png")))
            .unwrap();
        cases.push((stem, stored(i % 4, &heat), tri));
    }
    for border in ["pet", "background", "ignore"] {
        let json = d.join(format!("{border}.json"));
        let csv = d.join(format!("{border}.csv"));
        let (code, stdout, stderr) = run_eval(&[
            "--pred",
            pred.to_str().unwrap(),
            "--gt",
            gt.to_str().unwrap(),
            "--border",
            border,
            "--json",
            json.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        assert!(stdout.contains("12 images") && stdout.contains("pooled"), "{stdout}");
        let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let per = j["per_image"].as_array().unwrap();
        assert_eq!(per.len(), 12);
        let (mut sums, mut pooled) = ([0.0f64; 4], [0u64; 4]);
        for ((stem, heat, tri), got) in cases.iter().zip(per) {
            assert_eq!(got["stem"].as_str().unwrap(), stem);
            let t = reference_threshold(heat, 0.7f32 as f64);
            // Keep the counted pixels only, as the border rule says.
            let keep: Vec<usize> = (0..tri.len()).filter(|&i| !(tri[i] == 3 && border == "ignore")).collect();
            let p: Vec<bool> = keep.iter().map(|&i| heat[i] as f64 > t).collect();
            let g: Vec<bool> = keep.iter().map(|&i| tri[i] == 1 || (tri[i] == 3 && border == "pet")).collect();
            let r = reference_scores(&p, &g);
            let names = ["iou", "dice", "f2", "accuracy"];
            for k in 0..4 {
                let v = got["scores"][names[k]].as_f64().unwrap();
                assert!((v - r[k]).abs() < 1e-9, "{border} {stem} {}: {v} vs {}", names[k], r[k]);
                sums[k] += r[k];
            }
            let tp = p.iter().zip(&g).filter(|(a, b)| **a && **b).count() as u64;
            let fp = p.iter().zip(&g).filter(|(a, b)| **a && !**b).count() as u64;
            let fn_ = p.iter().zip(&g).filter(|(a, b)| !**a && **b).count() as u64;
            let tn = p.len() as u64 - tp - fp - fn_;
            for (acc, v) in pooled.iter_mut().zip([tp, fp, fn_, tn]) {
                *acc += v;
            }
        }
        let [tp, fp, fn_, tn] = pooled.map(|v| v as f64);
        let want_pooled = [
            tp / (tp + fp + fn_),
            2.0 * tp / (2.0 * tp + fp + fn_),
            5.0 * tp / (5.0 * tp + 4.0 * fn_ + fp),
            (tp + tn) / (tp + fp + fn_ + tn),
        ];
        for (k, name) in ["iou", "dice", "f2", "accuracy"].iter().enumerate() {
            let mean = j["mean"][name].as_f64().unwrap();
            assert!((mean - sums[k] / 12.0).abs() < 1e-9, "{border} mean {name}");
            let pool = j["pooled"][name].as_f64().unwrap();
            assert!((pool - want_pooled[k]).abs() < 1e-9, "{border} pooled {name}: {pool} vs {}", want_pooled[k]);
        }
        let rows = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(rows.lines().count(), 13);
        assert!(rows.starts_with("stem,threshold,iterations"));
    }
    std::fs::remove_dir_all(&d).ok();
}

/// The hand-worked cases through the whole command: an empty prediction, an empty ground
/// truth, both empty, all ones; and a fixed threshold.
#[test]
fn edge_cases_through_the_command() {
    let d = scratch("edges");
    let (pred, gt) = (d.join("pred"), d.join("gt"));
    std::fs::create_dir_all(&pred).unwrap();
    std::fs::create_dir_all(&gt).unwrap();
    let save = |dir: &Path, name: &str, px: Vec<u8>| {
        image::GrayImage::from_raw(4, 1, px).unwrap().save(dir.join(name)).unwrap();
    };
    save(&pred, "empty_pred.png", vec![0; 4]);
    save(&gt, "empty_pred.png", vec![0, 255, 255, 0]);
    save(&pred, "empty_gt.png", vec![0, 255, 255, 0]);
    save(&gt, "empty_gt.png", vec![0; 4]);
    save(&pred, "both_empty.png", vec![0; 4]);
    save(&gt, "both_empty.png", vec![0; 4]);
    save(&pred, "all_ones.png", vec![255; 4]);
    save(&gt, "all_ones.png", vec![0, 255, 255, 255]);
    let json = d.join("e.json");
    let (code, _, err) =
        run_eval(&["--pred", pred.to_str().unwrap(), "--gt", gt.to_str().unwrap(), "--json", json.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let get = |stem: &str| {
        let r = j["per_image"].as_array().unwrap().iter().find(|r| r["stem"] == stem).unwrap().clone();
        ["iou", "dice", "f2", "accuracy"].map(|k| r["scores"][k].as_f64().unwrap())
    };
    assert_eq!(get("empty_pred"), [0.0, 0.0, 0.0, 0.5]);
    assert_eq!(get("empty_gt"), [0.0, 0.0, 0.0, 0.5]);
    assert_eq!(get("both_empty"), [1.0, 1.0, 1.0, 1.0]);
    let a = get("all_ones");
    assert!((a[0] - 0.75).abs() < 1e-12 && (a[1] - 6.0 / 7.0).abs() < 1e-12 && (a[2] - 15.0 / 16.0).abs() < 1e-12);
    // A fixed threshold of 1.0 keeps nothing (foreground is strictly above it).
    let (code, _, _) = run_eval(&[
        "--pred",
        pred.to_str().unwrap(),
        "--gt",
        gt.to_str().unwrap(),
        "--binarize",
        "fixed",
        "--threshold",
        "1",
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["pooled"]["iou"].as_f64().unwrap(), 0.0);
    std::fs::remove_dir_all(&d).ok();
}

/// A dataset made by `dynadog generate` scored against itself: its masks as predictions and
/// as ground truth give exactly 1, and its coco.json reads as ground truth.
#[test]
fn a_dataset_scores_perfectly_against_itself() {
    let d = scratch("self");
    let cfg = d.join("c.toml");
    std::fs::write(&cfg, "seed = 3\nwidth = 96\nheight = 64\nspp = 2\nmax_depth = 2\n").unwrap();
    let out = d.join("ds");
    let st = exe()
        .args([
            "generate",
            "--quiet",
            "--count",
            "3",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .status()
        .unwrap();
    assert!(st.success());
    let masks = out.join("masks");
    let json = d.join("s.json");
    for gt in [masks.clone(), out.join("coco.json")] {
        let (code, _, err) = run_eval(&[
            "--pred",
            masks.to_str().unwrap(),
            "--gt",
            gt.to_str().unwrap(),
            "--binarize",
            "fixed",
            "--threshold",
            "0.499",
            "--json",
            json.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(j["images"], 3);
        assert_eq!(j["pooled"]["iou"].as_f64().unwrap(), 1.0, "against {}", gt.display());
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn unmatched_and_bad_files_are_reported() {
    let d = scratch("bad");
    let (pred, gt) = (d.join("pred"), d.join("gt"));
    std::fs::create_dir_all(&pred).unwrap();
    std::fs::create_dir_all(&gt).unwrap();
    let save =
        |p: PathBuf, w: u32| image::GrayImage::from_raw(w, 2, vec![200; (w * 2) as usize]).unwrap().save(p).unwrap();
    save(pred.join("a.png"), 2);
    save(gt.join("a.png"), 2);
    save(gt.join("b.png"), 2);
    save(pred.join("c.png"), 2);
    std::fs::write(pred.join("notes.txt"), "hi").unwrap();
    let (p, g) = (pred.to_str().unwrap(), gt.to_str().unwrap());
    let (code, _, err) = run_eval(&["--pred", p, "--gt", g]);
    assert_eq!(code, 2);
    assert!(err.contains("no ground truth for 1 of the predictions: \"c\"") && err.lines().count() == 1, "{err}");
    std::fs::remove_file(pred.join("c.png")).unwrap();
    let (code, _, err) = run_eval(&["--pred", p, "--gt", g]);
    assert_eq!(code, 2);
    assert!(err.contains("no prediction for 1 of the ground-truth images: \"b\""), "{err}");
    let json = d.join("u.json");
    let (code, out, err) = run_eval(&["--pred", p, "--gt", g, "--allow-unmatched", "--json", json.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("left out: 1 ground-truth images without a prediction: \"b\""), "{out}");
    assert!(out.contains("ignored: 1 files that are not heatmaps: \"notes.txt\""), "{out}");
    let j: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["missing_predictions"], serde_json::json!(["b"]));
    // A corrupt prediction, a size mismatch, a missing folder, a bad option: one line, exit 2.
    std::fs::remove_file(gt.join("b.png")).unwrap();
    std::fs::write(pred.join("a.png"), b"\x89PNG\r\n\x1a\nbroken").unwrap();
    let (code, _, err) = run_eval(&["--pred", p, "--gt", g]);
    assert!(code == 2 && err.contains("a.png") && err.lines().count() == 1, "{err}");
    save(pred.join("a.png"), 3);
    let (code, _, err) = run_eval(&["--pred", p, "--gt", g]);
    assert!(code == 2 && err.contains("prediction is 3 x 2 but its ground truth"), "{err}");
    let (code, _, err) = run_eval(&["--pred", d.join("nope").to_str().unwrap(), "--gt", g]);
    assert!(code == 2 && err.contains("nope"), "{err}");
    let (code, _, err) = run_eval(&["--pred", p, "--gt", g, "--init-threshold", "7"]);
    assert!(code == 2 && err.contains("--init-threshold"), "{err}");
    let (code, _, err) = run_eval(&["--pred", p, "--gt", d.join("gt.json").to_str().unwrap()]);
    assert!(code == 2 && err.contains("gt.json"), "{err}");
    std::fs::write(d.join("gt.json"), "{\"images\": [").unwrap();
    let (code, _, err) = run_eval(&["--pred", p, "--gt", d.join("gt.json").to_str().unwrap()]);
    assert!(code == 2 && err.contains("gt.json:1"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn trimap_detection_follows_the_levels() {
    let d = scratch("tri");
    let p = d.join("t.png");
    image::GrayImage::from_raw(3, 1, vec![1, 2, 3]).unwrap().save(&p).unwrap();
    let read = |format, border| dynadog::eval::ground_truth::read_png_truth(&p, GtOptions { format, border }).unwrap();
    assert_eq!(read(GtFormat::Auto, Border::Pet).kind, "trimap");
    assert_eq!(read(GtFormat::Auto, Border::Ignore).truth[2], Truth::Ignore);
    assert_eq!(read(GtFormat::Mask, Border::Pet).kind, "mask");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn npy_orders_and_dtypes() {
    use dynadog::eval::heatmap::read_heatmap;
    let d = scratch("npy");
    // 2 x 3, C order, float32.
    let vals = [0.0f32, 0.5, 1.0, 0.25, 0.75, 0.125];
    let data: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
    let p = d.join("c.npy");
    std::fs::write(&p, npy_bytes("<f4", false, "(2, 3)", &data)).unwrap();
    let h = read_heatmap(&p).unwrap();
    assert_eq!((h.width, h.height), (3, 2));
    assert_eq!(h.values, vals);
    // The same array in Fortran order (columns first).
    let cols = [0.0f32, 0.25, 0.5, 0.75, 1.0, 0.125];
    let data: Vec<u8> = cols.iter().flat_map(|v| v.to_le_bytes()).collect();
    let p = d.join("f.npy");
    std::fs::write(&p, npy_bytes("<f4", true, "(2, 3)", &data)).unwrap();
    assert_eq!(read_heatmap(&p).unwrap().values, vals);
    // uint8, H x W x 1.
    let p = d.join("u8.npy");
    std::fs::write(&p, npy_bytes("|u1", false, "(2, 1, 1)", &[0, 255])).unwrap();
    let h = read_heatmap(&p).unwrap();
    assert_eq!((h.width, h.height, h.values.clone()), (1, 2, vec![0.0, 1.0]));
    // Logits are refused.
    let p = d.join("logit.npy");
    std::fs::write(&p, npy_bytes("<f8", false, "(1, 1)", &3.5f64.to_le_bytes())).unwrap();
    let e = read_heatmap(&p).unwrap_err().to_string();
    assert!(e.contains("outside [0, 1]") && e.contains("logit.npy"), "{e}");
    // A colour array, and garbage.
    let p = d.join("rgb.npy");
    std::fs::write(&p, npy_bytes("|u1", false, "(2, 2, 3)", &[0; 12])).unwrap();
    assert!(read_heatmap(&p).unwrap_err().to_string().contains("shape"));
    let p = d.join("junk.npy");
    std::fs::write(&p, b"hello").unwrap();
    assert!(read_heatmap(&p).unwrap_err().to_string().contains("not an NPY"));
    std::fs::remove_dir_all(&d).ok();
}
