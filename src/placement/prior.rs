//! The placement prior: sizes and centres of real dog bounding boxes, relative to their
//! images, read from StanfordExtra or COCO annotations (or the bundled default).
//!
//! DynaDog+T fits two distributions to real boxes: how much of the image a box covers (which
//! sets the dog's distance from the camera) and where boxes of a given size sit (which sets
//! where the rendered dog is moved to). This module holds the records both are drawn from.

use crate::error::{Error, Result};
use serde_json::Value;
use std::path::Path;

/// One real box, in fractions of its image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxRecord {
    /// Width / image width.
    pub w: f32,
    /// Height / image height.
    pub h: f32,
    /// Centre x / image width.
    pub cx: f32,
    /// Centre y / image height (0 at the top).
    pub cy: f32,
}

impl BoxRecord {
    /// Fraction of the image the box covers.
    pub fn area(&self) -> f32 {
        self.w * self.h
    }
}

/// A set of real boxes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxPrior {
    /// The boxes.
    pub records: Vec<BoxRecord>,
    /// Where they came from (a file name, or "bundled default").
    pub source: String,
}

/// A box `[x, y, w, h]` in pixels of a `width x height` image, if it is valid.
fn record(bbox: &[f64], width: f64, height: f64) -> Option<BoxRecord> {
    let [x, y, w, h] = <[f64; 4]>::try_from(bbox).ok()?;
    let ok =
        [x, y, w, h, width, height].iter().all(|v| v.is_finite()) && w > 0.0 && h > 0.0 && width > 0.0 && height > 0.0;
    // Clip to the image: annotation tools sometimes run a pixel over.
    let (x0, y0) = (x.max(0.0), y.max(0.0));
    let (x1, y1) = ((x + w).min(width), (y + h).min(height));
    (ok && x1 > x0 && y1 > y0).then(|| BoxRecord {
        w: ((x1 - x0) / width) as f32,
        h: ((y1 - y0) / height) as f32,
        cx: ((x0 + x1) / 2.0 / width) as f32,
        cy: ((y0 + y1) / 2.0 / height) as f32,
    })
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
}

impl BoxPrior {
    /// Reads a StanfordExtra JSON (a list of records with `img_width`, `img_height` and
    /// `img_bbox` = \[x, y, w, h\]) or a COCO annotation file (`images` with `width`/`height`,
    /// `annotations` with `bbox`, `categories`; only the category named "dog" is used).
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, e.to_string()))?;
        let json: Value = serde_json::from_str(&text)
            .map_err(|e| Error::line(path, e.line() as u32, format!("not valid JSON: {e}")))?;
        let records = if let Some(list) = json.as_array() {
            Self::stanford_extra(list, path)?
        } else if json.get("annotations").is_some() {
            Self::coco(&json, path)?
        } else {
            return Err(Error::file(path, "neither a StanfordExtra list nor a COCO annotation file"));
        };
        if records.len() < 3 {
            return Err(Error::file(
                path,
                format!("only {} usable dog boxes; the prior needs at least 3", records.len()),
            ));
        }
        Ok(Self { records, source: path.display().to_string() })
    }

    fn stanford_extra(list: &[Value], path: &Path) -> Result<Vec<BoxRecord>> {
        let mut out = Vec::new();
        for (i, r) in list.iter().enumerate() {
            let field = |k: &str| r.get(k).and_then(num);
            let (Some(w), Some(h)) = (field("img_width"), field("img_height")) else {
                return Err(Error::file(path, format!("record {i}: img_width and img_height must be numbers")));
            };
            let bbox: Option<Vec<f64>> =
                r.get("img_bbox").and_then(Value::as_array).map(|a| a.iter().filter_map(num).collect());
            let Some(bbox) = bbox else {
                return Err(Error::file(path, format!("record {i}: img_bbox must be [x, y, w, h]")));
            };
            // Records marked as showing several dogs describe only one of them: skipped.
            if r.get("is_multiple_dogs").and_then(Value::as_bool) == Some(true) {
                continue;
            }
            match record(&bbox, w, h) {
                Some(b) => out.push(b),
                None => {
                    return Err(Error::file(
                        path,
                        format!("record {i}: img_bbox {bbox:?} does not fit a {w} x {h} image"),
                    ));
                }
            }
        }
        Ok(out)
    }

    fn coco(json: &Value, path: &Path) -> Result<Vec<BoxRecord>> {
        let bad = |m: &str| Error::file(path, m.to_string());
        let dog = json["categories"]
            .as_array()
            .and_then(|c| c.iter().find(|c| c["name"].as_str() == Some("dog")))
            .and_then(|c| c["id"].as_i64())
            .ok_or_else(|| bad("no category named \"dog\""))?;
        let mut sizes = std::collections::HashMap::new();
        for img in json["images"].as_array().ok_or_else(|| bad("\"images\" must be a list"))? {
            if let (Some(id), Some(w), Some(h)) = (img["id"].as_i64(), num(&img["width"]), num(&img["height"])) {
                sizes.insert(id, (w, h));
            }
        }
        let mut out = Vec::new();
        for (i, a) in
            json["annotations"].as_array().ok_or_else(|| bad("\"annotations\" must be a list"))?.iter().enumerate()
        {
            if a["category_id"].as_i64() != Some(dog) || a["iscrowd"].as_i64() == Some(1) {
                continue;
            }
            let (w, h) = a["image_id"]
                .as_i64()
                .and_then(|id| sizes.get(&id).copied())
                .ok_or_else(|| Error::file(path, format!("annotation {i}: unknown image_id")))?;
            let bbox: Vec<f64> = a["bbox"].as_array().map(|b| b.iter().filter_map(num).collect()).unwrap_or_default();
            match record(&bbox, w, h) {
                Some(b) => out.push(b),
                None => {
                    return Err(Error::file(
                        path,
                        format!("annotation {i}: bbox {bbox:?} does not fit a {w} x {h} image"),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The bundled default, used without `--prior`. It is not fitted to any dataset (none can
    /// be shipped): box areas are log-uniform from 4% to 64% of the image, aspect ratios
    /// (w/h in image fractions, on a 16:9 frame) from 0.5 to 1.4, and centres scatter around
    /// the middle, a little below it, less for big boxes (which cannot sit near an edge).
    /// Pass real annotations with `--prior` to learn placement from photos, as the paper does.
    pub fn bundled() -> Self {
        let mut records = Vec::new();
        let n = 24;
        for i in 0..n {
            for j in 0..n {
                // A regular design, so the default needs no random numbers.
                let (s, t) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let area = 0.04 * 16f32.powf(s);
                let aspect = 0.5 + 0.9 * t;
                let (w, h) = ((area * aspect).sqrt().min(0.98), (area / aspect).sqrt().min(0.98));
                let phase = (i * 7 + j * 13) as f32 * 0.618_034;
                let (ox, oy) = ((phase * std::f32::consts::TAU).cos(), (phase * std::f32::consts::TAU * 1.7).sin());
                let room = |extent: f32| ((1.0 - extent) / 2.0).max(0.0);
                let cx = 0.5 + ox * 0.6 * room(w);
                let cy = 0.54 + oy * 0.6 * room(h);
                records.push(BoxRecord {
                    w,
                    h,
                    cx: cx.clamp(w / 2.0, 1.0 - w / 2.0),
                    cy: cy.clamp(h / 2.0, 1.0 - h / 2.0),
                });
            }
        }
        Self { records, source: "bundled default".into() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_default_is_valid() {
        let p = BoxPrior::bundled();
        assert!(p.records.len() > 100);
        for r in &p.records {
            assert!(r.w > 0.0 && r.h > 0.0 && r.w <= 1.0 && r.h <= 1.0);
            assert!(r.cx - r.w / 2.0 >= -1e-6 && r.cx + r.w / 2.0 <= 1.0 + 1e-6);
            assert!(r.cy - r.h / 2.0 >= -1e-6 && r.cy + r.h / 2.0 <= 1.0 + 1e-6);
        }
    }

    fn data(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/prior").join(name)
    }

    #[test]
    fn reads_a_stanford_extra_file() {
        // A hand-made file in StanfordExtra's format (its values are not from the dataset).
        let p = BoxPrior::read(&data("stanford_extra_sample.json")).unwrap();
        assert_eq!(p.records.len(), 5, "the multi-dog record is skipped");
        let r = p.records[0];
        assert!((r.w - 301.0 / 500.0).abs() < 1e-6 && (r.cy - (10.0 + 176.0) / 375.0).abs() < 1e-6);
    }

    #[test]
    fn reads_coco_and_refuses_bad_files() {
        let dir = std::env::temp_dir().join(format!("dynadog-prior-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let coco = dir.join("coco.json");
        let anns: Vec<String> = (0..4)
            .map(|i| {
                format!(r#"{{"image_id": 1, "category_id": 18, "bbox": [{}, 10, 100, 50], "iscrowd": 0}}"#, 10 * i)
            })
            .collect();
        std::fs::write(
            &coco,
            format!(
                r#"{{"images": [{{"id": 1, "width": 640, "height": 480}}], "categories": [{{"id": 18, "name": "dog"}}, {{"id": 1, "name": "person"}}],
                "annotations": [{}, {{"image_id": 1, "category_id": 1, "bbox": [0, 0, 5, 5]}}]}}"#,
                anns.join(",")
            ),
        )
        .unwrap();
        let p = BoxPrior::read(&coco).unwrap();
        assert_eq!(p.records.len(), 4);
        assert!((p.records[0].w - 100.0 / 640.0).abs() < 1e-6);
        let bad = dir.join("bad.json");
        std::fs::write(&bad, "[\n  {\"img_width\": 10,\n").unwrap();
        let e = BoxPrior::read(&bad).unwrap_err().to_string();
        assert!(e.contains("bad.json:") && e.contains("JSON"), "{e}");
        std::fs::write(&bad, r#"[{"img_width": 10, "img_height": 10, "img_bbox": [0, 0, 50, 5]}]"#).unwrap();
        let e = BoxPrior::read(&bad).unwrap_err().to_string();
        assert!(e.contains("only 1 usable"), "{e}");
        assert!(BoxPrior::read(&dir.join("missing.json")).unwrap_err().to_string().contains("missing.json"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn boxes_are_clipped_and_normalised() {
        let r = record(&[-2.0, 10.0, 52.0, 40.0], 100.0, 50.0).unwrap();
        assert_eq!((r.w, r.h, r.cx, r.cy), (0.5, 0.8, 0.25, 0.6));
        assert!(record(&[0.0, 0.0, 0.0, 10.0], 100.0, 50.0).is_none());
        assert!(record(&[0.0, 0.0, 10.0], 100.0, 50.0).is_none());
    }
}
