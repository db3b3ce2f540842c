//! `dynadog report`: a dataset at a glance, in one self-contained HTML page. The statistics
//! are read from the dataset folder ([`collect`]) and, with a folder of real photos, the same
//! image statistics of those ([`image_stats`]); [`plots`] draws the charts, [`gallery`] the
//! samples with their labels, [`html`] lays out the page.

pub mod collect;
pub mod gallery;
pub mod html;
pub mod image_stats;
pub mod plots;

use crate::error::{Error, Result};
use crate::model::keypoints::Convention;
use std::path::PathBuf;

/// What to report on.
#[derive(Clone, Debug)]
pub struct ReportOptions {
    /// The dataset folder.
    pub dataset: PathBuf,
    /// A folder of real photos to compare with.
    pub real: Option<PathBuf>,
    /// Real photos read at most (evenly through the sorted list).
    pub max_real: usize,
    /// Samples in the gallery.
    pub gallery: usize,
    /// The page.
    pub output: PathBuf,
    /// Show progress bars.
    pub progress: bool,
}

/// What the page holds, for the command's last line.
#[derive(Clone, Debug)]
pub struct ReportSummary {
    /// Samples read.
    pub samples: usize,
    /// Real photos read.
    pub real_photos: usize,
    /// Size of the page in bytes.
    pub bytes: usize,
}

/// Thumbnails of real photos shown.
const REAL_THUMBNAILS: usize = 12;

/// Builds the page and writes it (atomically).
pub fn write_report(opts: &ReportOptions) -> Result<ReportSummary> {
    if opts.max_real == 0 {
        return Err(Error::msg("--max-real must be at least 1"));
    }
    let st = collect::collect(&opts.dataset, opts.progress)?;
    let real = match &opts.real {
        Some(dir) => {
            let (stats, used, found) = collect::real_photos(dir, opts.max_real, st.size.1.max(1), opts.progress)?;
            let step = used.len().div_ceil(REAL_THUMBNAILS).max(1);
            let thumbnails: Vec<Vec<u8>> = used
                .iter()
                .step_by(step)
                .take(REAL_THUMBNAILS)
                .map(|p| gallery::thumbnail(p, 120))
                .collect::<Result<_>>()?;
            Some((dir.display().to_string(), found, stats, thumbnails))
        }
        None => None,
    };
    let conv = st
        .config
        .as_ref()
        .and_then(|c| Convention::from_name(&c.labels.coco_keypoints))
        .unwrap_or(Convention::StanfordExtra);
    // The gallery: samples spread evenly over the ids.
    let n = st.ids.len();
    let take = opts.gallery.min(n);
    let ids: Vec<u64> = (0..take).map(|i| st.ids[i * n / take.max(1)]).collect();
    let tiles = gallery::tiles(&opts.dataset, &ids, conv)?;
    let real_set = real.as_ref().map(|(name, found, stats, thumbnails)| html::RealSet {
        name: name.clone(),
        found: *found,
        stats,
        thumbnails: thumbnails.clone(),
    });
    let page = html::page(&opts.dataset.display().to_string(), &st, real_set.as_ref(), &tiles)?;
    crate::output::write_text(&opts.output, &page)?;
    Ok(ReportSummary {
        samples: st.count,
        real_photos: real.as_ref().map(|r| r.2.per_image.len()).unwrap_or(0),
        bytes: page.len(),
    })
}
