//! `dynadog generate`: makes the samples of a dataset (or of one shard of it) that are not
//! finished yet, then, for a whole dataset, the per-dataset files.
//!
//! Samples run a few at a time in parallel, each rendering its tiles in parallel too, so the
//! serial stages of one (skinning, labels, encoding) overlap the rendering of another. A
//! sample's bytes depend on (config, id) only, so any thread count or shard split gives the
//! same files; a killed run is resumed by running the same command again.

use super::config::DatasetConfig;
use super::files::{CONFIG_FILE, labels_path, prepare, write_sample};
use super::manifest::{finalize, manifest_line};
use super::sample::Generator;
use super::shard::Shard;
use crate::composite::background::BackgroundSet;
use crate::error::{Error, Result};
use crate::model::dog::{DogModel, default_model_path};
use crate::model::sample::{clips_dir, load_clip};
use crate::placement::prior::BoxPrior;
use rayon::prelude::*;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// How to run.
#[derive(Clone, Debug)]
pub struct GenerateOptions {
    /// Output folder.
    pub out: PathBuf,
    /// The resolved config.
    pub cfg: DatasetConfig,
    /// The part of the dataset to make.
    pub shard: Shard,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Show progress on stderr.
    pub progress: bool,
    /// The ray-tracing backend.
    pub backend: crate::accel::Backend,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct GenerateSummary {
    /// Samples of this shard.
    pub owned: u64,
    /// Samples made by this run.
    pub made: u64,
    /// Samples found finished and kept.
    pub kept: u64,
    /// Wall time of the samples made, seconds.
    pub seconds: f64,
}

/// Checks `out` is empty, or holds the same dataset (same config but perhaps another count),
/// and writes the resolved config.
fn claim_output(out: &Path, cfg: &DatasetConfig) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::file(out, format!("cannot create the output folder: {e}")))?;
    let path = out.join(CONFIG_FILE);
    if path.exists() {
        let old = DatasetConfig::read(&path)?;
        if !cfg.same_dataset(&old) {
            return Err(Error::file(
                &path,
                "this folder holds a dataset made with other settings: use another --out, or the settings in this file",
            ));
        }
        if old.count >= cfg.count {
            return Ok(());
        }
    }
    super::files::write_text(&path, &cfg.file_text())
}

/// Loads what every sample shares.
pub fn generator(cfg: &DatasetConfig) -> Result<Generator> {
    let model = DogModel::load(&default_model_path())?;
    for b in &cfg.shape.breeds {
        if model.shape.breed_index(b).is_none() {
            return Err(Error::msg(format!(
                "shape.breeds: unknown breed \"{b}\" (known: {})",
                model.shape.breeds.join(", ")
            )));
        }
    }
    for c in &cfg.texture.coats {
        if model.texture.coat(c).is_none() {
            return Err(Error::msg(format!("texture.coats: unknown coat \"{c}\"")));
        }
    }
    let names: Vec<String> = if cfg.pose.clips.is_empty() {
        let dir = clips_dir();
        let mut n: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| Error::file(&dir, format!("cannot list the clips: {e}")))?
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "bvh"))
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect();
        n.sort();
        n
    } else {
        cfg.pose.clips.clone()
    };
    let clips = names.iter().map(|n| Ok((n.clone(), load_clip(n)?))).collect::<Result<Vec<_>>>()?;
    if clips.is_empty() {
        return Err(Error::msg("no motion clips found"));
    }
    let prior = match &cfg.placement.prior {
        Some(p) => BoxPrior::read(p)?,
        None => BoxPrior::bundled(),
    };
    let backgrounds = match &cfg.background.dir {
        Some(d) => BackgroundSet::open(
            d,
            Some(&cfg.background.classes).filter(|c| !c.is_empty()).map(|c| c.as_slice()),
            cfg.background.exclude.as_deref(),
        )?,
        None => BackgroundSet::bundled()?,
    };
    let envmaps = cfg
        .lights
        .envmaps
        .iter()
        .map(|p| Ok(std::sync::Arc::new(crate::emitter::envmap::load_image(p)?)))
        .collect::<Result<Vec<_>>>()?;
    let user_dog = match &cfg.dog.file {
        Some(f) => Some(super::user_dog::UserDog::load(f, cfg.dog.joint_map.as_deref())?),
        None if cfg.dog.joint_map.is_some() => return Err(Error::msg("--joint-map needs --dog")),
        None => None,
    };
    Ok(Generator {
        cfg: cfg.clone(),
        model,
        user_dog,
        clips,
        prior,
        backgrounds,
        envmaps,
        bad_backgrounds: Mutex::new(Default::default()),
        backend: Default::default(),
    })
}

/// Progress: a bar with rate and ETA on a terminal, a plain line every few seconds otherwise.
struct Progress {
    bar: indicatif::ProgressBar,
    plain: bool,
    total: u64,
    done: Mutex<(u64, Instant)>,
    start: Instant,
}

impl Progress {
    fn new(total: u64, enabled: bool) -> Self {
        let terminal = std::io::stderr().is_terminal();
        let bar = if enabled && terminal {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "generating [{bar:40}] {pos}/{len} samples, {per_sec}, {elapsed_precise} (eta {eta})",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            b
        } else {
            indicatif::ProgressBar::hidden()
        };
        let now = Instant::now();
        Self { bar, plain: enabled && !terminal, total, done: Mutex::new((0, now)), start: now }
    }

    fn tick(&self) {
        self.bar.inc(1);
        if let Ok(mut d) = self.done.lock() {
            d.0 += 1;
            if self.plain && (d.1.elapsed().as_secs_f64() >= 10.0 || d.0 == self.total) {
                d.1 = Instant::now();
                let t = self.start.elapsed().as_secs_f64();
                let rate = d.0 as f64 / t.max(1e-9);
                let eta = (self.total - d.0) as f64 / rate.max(1e-9);
                eprintln!("generated {}/{} samples, {:.1} images/min, eta {:.0} s", d.0, self.total, rate * 60.0, eta);
            }
        }
    }
}

/// Runs `generate`.
pub fn generate(opts: &GenerateOptions) -> Result<GenerateSummary> {
    let cfg = &opts.cfg;
    cfg.validate()?;
    let run = || -> Result<GenerateSummary> {
        let generator = Generator { backend: opts.backend, ..generator(cfg)? };
        claim_output(&opts.out, cfg)?;
        prepare(&opts.out)?;
        let owned: Vec<u64> = (0..cfg.count).filter(|&id| opts.shard.owns(id)).collect();
        let todo: Vec<u64> = owned.iter().copied().filter(|&id| !labels_path(&opts.out, id).exists()).collect();
        let kept = (owned.len() - todo.len()) as u64;
        let manifest_path = opts.out.join(shard_manifest_name(opts.shard));
        let manifest = Mutex::new(
            std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(&manifest_path)
                .map_err(|e| Error::file(&manifest_path, format!("cannot open: {e}")))?,
        );
        let progress = Progress::new(todo.len() as u64, opts.progress);
        let start = Instant::now();
        // A couple of samples per thread in flight: enough to overlap stages, bounded memory.
        let batch = (rayon::current_num_threads() * 2).max(2);
        for chunk in todo.chunks(batch) {
            chunk.par_iter().try_for_each(|&id| -> Result<()> {
                let s = generator.make(id)?;
                write_sample(&opts.out, &s)?;
                let line = manifest_line(&s.labels);
                let mut f = manifest.lock().map_err(|_| Error::msg("manifest lock poisoned"))?;
                f.write_all(line.as_bytes())
                    .and_then(|_| f.flush())
                    .map_err(|e| Error::file(&manifest_path, format!("cannot append: {e}")))?;
                progress.tick();
                Ok(())
            })?;
        }
        progress.bar.finish_and_clear();
        let seconds = start.elapsed().as_secs_f64();
        drop(manifest);
        if opts.shard == Shard::ALL {
            finalize(&opts.out, cfg)?;
        } else {
            super::manifest::rewrite_sorted(&opts.out, &manifest_path, &owned)?;
        }
        Ok(GenerateSummary { owned: owned.len() as u64, made: todo.len() as u64, kept, seconds })
    };
    crate::threads::with_threads(opts.threads, run)?
}

/// The manifest a run appends to: `manifest.jsonl` for a whole dataset, one per shard
/// otherwise (merged by `dynadog merge`).
pub fn shard_manifest_name(shard: Shard) -> String {
    if shard == Shard::ALL {
        "manifest.jsonl".into()
    } else {
        format!("manifest.shard-{}-of-{}.jsonl", shard.index, shard.count)
    }
}
