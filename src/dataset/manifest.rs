//! The per-dataset files, rebuilt from the per-sample label files at the end of a whole run or
//! by `dynadog merge` after a sharded one: `manifest.jsonl` (a line per finished sample, in id
//! order), `coco.json` and `contact_sheet.png`. Being rebuilt from finished samples only, they
//! never list an unfinished one, and their bytes do not depend on the order samples finished.

use super::coco::{CocoImage, CocoInstance, KeypointSchema, Rle, coco_document, validate, write_document};
use super::config::DatasetConfig;
use super::files::{CONFIG_FILE, labels_path, read_labels, write_text};
use super::sample::file_stem;
use crate::error::{Error, Result};
use crate::model::keypoints::Convention;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The manifest line of a sample (with its newline).
pub fn manifest_line(labels: &Value) -> String {
    let line = json!({
        "id": labels["id"],
        "image": labels["files"]["image"],
        "mask": labels["files"]["mask"],
        "parts": labels["files"]["parts"],
        "aovs": labels["files"]["aovs"],
        "labels": format!("labels/{}.json", file_stem(labels["id"].as_u64().unwrap_or(0))),
        "breed": labels["dog"]["breed"],
        "coat": labels["dog"]["coat"],
        "clip": labels["pose"]["clip"],
        "bbox": labels["bbox"],
    });
    format!("{line}\n")
}

/// Ids of the finished samples in `out`, sorted.
pub fn finished_ids(out: &Path) -> Result<Vec<u64>> {
    let dir = out.join("labels");
    let mut ids: Vec<u64> = std::fs::read_dir(&dir)
        .map_err(|e| Error::file(&dir, format!("cannot list: {e}")))?
        .flatten()
        .filter_map(|e| {
            let p = e.path();
            (p.extension()? == "json").then_some(())?;
            p.file_stem()?.to_str()?.parse::<u64>().ok()
        })
        .collect();
    ids.sort_unstable();
    Ok(ids)
}

/// Rewrites `manifest` with the lines of the finished samples among `ids`, in id order.
pub fn rewrite_sorted(out: &Path, manifest: &Path, ids: &[u64]) -> Result<()> {
    let mut text = String::new();
    for &id in ids {
        let p = labels_path(out, id);
        if p.exists() {
            text += &manifest_line(&read_labels(&p)?);
        }
    }
    write_text(manifest, &text)
}

/// Builds `manifest.jsonl`, `coco.json` and `contact_sheet.png` of `out` from its finished
/// samples (ids below `cfg.count`).
pub fn finalize(out: &Path, cfg: &DatasetConfig) -> Result<()> {
    let ids: Vec<u64> = finished_ids(out)?.into_iter().filter(|&i| i < cfg.count).collect();
    let conv = Convention::from_name(&cfg.labels.coco_keypoints).unwrap_or(Convention::StanfordExtra);
    let mut manifest = String::new();
    let (mut images, mut instances) = (Vec::new(), Vec::new());
    for &id in &ids {
        let labels = read_labels(&labels_path(out, id))?;
        manifest += &manifest_line(&labels);
        let (w, h) = (cfg.width, cfg.height);
        let file = labels["files"]["image"].as_str().unwrap_or_default().to_string();
        let mask_rel = labels["files"]["mask"].as_str().unwrap_or_default();
        let mask_path = out.join(mask_rel);
        let mask = image::open(&mask_path)
            .map_err(|e| Error::file(&mask_path, format!("cannot read the mask: {e}")))?
            .into_luma8();
        if mask.dimensions() != (w, h) {
            return Err(Error::file(&mask_path, format!("mask is not {w}x{h}")));
        }
        let rle = Rle::from_coverage(mask.as_raw(), w, h)?;
        // COCO's box is the visible extent, the box of the segmentation; the label file's
        // `bbox` is the exact box of the projected mesh (it also covers parts thinner than
        // half a pixel, which the thresholded mask drops).
        let bbox = rle.bbox().unwrap_or([0.0; 4]);
        // By name in the convention's slot order: a slot the dog lacks (a user's dog whose
        // map gives no such landmark) is not labelled, (0, 0, 0) as COCO writes it.
        let listed = labels["keypoints"][conv.name()].as_array().cloned().unwrap_or_default();
        let keypoints = conv
            .slots()
            .iter()
            .map(|(name, _)| {
                let k = listed.iter().find(|k| k["name"].as_str() == Some(name));
                let v = k.and_then(|k| k["visibility"].as_u64()).unwrap_or(0) as f32;
                match k {
                    Some(k) if v > 0.0 => {
                        [k["pixel"][0].as_f64().unwrap_or(0.0) as f32, k["pixel"][1].as_f64().unwrap_or(0.0) as f32, v]
                    }
                    _ => [0.0; 3],
                }
            })
            .collect();
        images.push(CocoImage { id, file_name: file, width: w, height: h });
        // COCOeval reads annotation id 0 as "unmatched": annotations count from 1.
        instances.push(CocoInstance { id: id + 1, image_id: id, bbox, keypoints, segmentation: rle });
    }
    write_text(&out.join("manifest.jsonl"), &manifest)?;
    let schema = KeypointSchema {
        names: conv.slots().iter().map(|(n, _)| n.to_string()).collect(),
        skeleton: conv.limbs().iter().map(|[a, b]| [*a as u32 + 1, *b as u32 + 1]).collect(),
    };
    let info = json!({
        "description": "dynadog synthetic dogs",
        "version": env!("CARGO_PKG_VERSION"),
        "keypoint_convention": conv.name(),
        "part_ids": std::iter::once("background").chain(crate::model::parts::PART_NAMES).collect::<Vec<_>>(),
        "seed": cfg.seed,
        "count": cfg.count,
    });
    validate(&images, &instances, &schema)?;
    let doc = coco_document(info, &images, &instances, &schema);
    write_document(&out.join("coco.json"), &doc)?;
    super::sheet::write_contact_sheet(out, &ids, conv)?;
    Ok(())
}

/// `dynadog merge DIR [DIR...]`: the first folder receives the finished samples of the others
/// (which must hold the same dataset), then its per-dataset files are rebuilt. With shards
/// that all wrote into one folder, `merge DIR` alone rebuilds them.
pub fn merge(dirs: &[PathBuf]) -> Result<usize> {
    let Some((dest, others)) = dirs.split_first() else {
        return Err(Error::msg("merge needs at least one dataset folder"));
    };
    let cfg_path = dest.join(CONFIG_FILE);
    let mut cfg = DatasetConfig::read(&cfg_path)?;
    for src in others {
        let other = DatasetConfig::read(&src.join(CONFIG_FILE))?;
        if !cfg.same_dataset(&other) {
            return Err(Error::file(
                src.join(CONFIG_FILE),
                "holds a dataset made with other settings than the first folder",
            ));
        }
        cfg.count = cfg.count.max(other.count);
        super::files::prepare(dest)?;
        for id in finished_ids(src)? {
            if labels_path(dest, id).exists() {
                continue;
            }
            let labels = read_labels(&labels_path(src, id))?;
            // Label file last, as when generating.
            for key in ["image", "mask", "parts", "aovs"] {
                let rel = labels["files"][key].as_str().unwrap_or_default();
                copy_atomic(&src.join(rel), &dest.join(rel))?;
            }
            copy_atomic(&labels_path(src, id), &labels_path(dest, id))?;
        }
    }
    write_text(&cfg_path, &cfg.file_text())?;
    finalize(dest, &cfg)?;
    Ok(finished_ids(dest)?.len())
}

fn copy_atomic(from: &Path, to: &Path) -> Result<()> {
    crate::output::atomic_write(to, |tmp| {
        std::fs::copy(from, tmp).map(|_| ()).map_err(|e| Error::file(from, format!("cannot copy: {e}")))
    })
}
