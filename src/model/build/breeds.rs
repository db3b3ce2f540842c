//! The breed library: typical proportions of real breeds (`assets/model/breeds.toml`, whose
//! header documents every parameter and its source) and the individuals drawn around them,
//! from which the shape space is fitted.

use crate::error::{Error, Result};
use crate::math::sampling::standard_normal;
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The bundled breed library, compiled in so that `model build` needs no files at run time.
pub const BUNDLED: &str = include_str!("../../../assets/model/breeds.toml");

/// Defines [`Proportions`], [`PARAMETERS`] and the breed file's table type from one list of
/// parameter names, so the three cannot drift apart.
macro_rules! proportions {
    ($($name:ident),* $(,)?) => {
        /// Names of the morphometric parameters, in the order of [`Proportions::values`].
        pub const PARAMETERS: [&str; COUNT] = [$(stringify!($name)),*];

        /// One breed's (or one dog's) proportions: see the header of `assets/model/breeds.toml`.
        #[derive(Clone, Debug, PartialEq)]
        #[allow(missing_docs)] // each field is documented in the breed file's header
        pub struct Proportions {
            $(pub $name: f32),*
        }

        impl Proportions {
            /// The parameters in the order of [`PARAMETERS`].
            pub fn values(&self) -> [f32; COUNT] {
                [$(self.$name),*]
            }

            /// Proportions from values in the order of [`PARAMETERS`].
            pub fn from_values(v: [f32; COUNT]) -> Self {
                let [$($name),*] = v;
                Self { $($name),* }
            }
        }

        /// A `[breeds.NAME]` table of the breed file (fields spelled out rather than flattened,
        /// so that errors keep their line numbers).
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct BreedEntry {
            group: String,
            coats: Vec<String>,
            $($name: f32),*
        }

        impl BreedEntry {
            fn proportions(&self) -> Proportions {
                Proportions { $($name: self.$name),* }
            }
        }
    };
}

/// Number of morphometric parameters.
pub const COUNT: usize = 19;

proportions!(
    height,
    length,
    leg,
    chest_depth,
    chest_width,
    tuck_up,
    neck,
    neck_girth,
    head,
    muzzle,
    skull_width,
    stop,
    ear_droop,
    ear_size,
    tail,
    tail_carriage,
    tail_curl,
    tail_girth,
    paw,
);

/// Plausible range of each parameter (same order): breeds outside them are refused, and
/// individuals are clamped into them.
pub const RANGES: [(f32, f32); COUNT] = [
    (0.12, 1.0),  // height, m: a small chihuahua to a tall Irish wolfhound
    (0.85, 2.2),  // length
    (0.25, 0.65), // leg
    (0.35, 0.72), // chest_depth
    (0.2, 0.85),  // chest_width
    (0.0, 1.0),   // tuck_up
    (0.15, 0.55), // neck
    (0.4, 1.0),   // neck_girth
    (0.3, 1.1),   // head
    (0.05, 0.62), // muzzle
    (0.3, 1.0),   // skull_width
    (0.0, 1.0),   // stop
    (0.0, 1.0),   // ear_droop
    (0.15, 1.0),  // ear_size
    (0.05, 1.1),  // tail
    (-1.0, 1.0),  // tail_carriage
    (0.0, 1.0),   // tail_curl
    (0.1, 0.5),   // tail_girth
    (0.07, 0.25), // paw
];

/// A breed of the library.
#[derive(Clone, Debug, PartialEq)]
pub struct Breed {
    /// Name (the table's key).
    pub name: String,
    /// Morphological group (sighthound, molosser, ...).
    pub group: String,
    /// Typical proportions.
    pub mean: Proportions,
    /// Typical coats, most common first.
    pub coats: Vec<String>,
}

/// How individuals vary around their breed.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Individuals {
    /// Individuals drawn per breed (besides the breed mean itself).
    pub per_breed: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// Relative spread of the height.
    pub height_spread: f32,
    /// Relative spread of the proportions.
    pub proportion_spread: f32,
    /// Absolute spread of the ear and tail shape parameters.
    pub ear_spread: f32,
}

/// The whole library.
#[derive(Clone, Debug, PartialEq)]
pub struct BreedLibrary {
    /// Breeds in name order.
    pub breeds: Vec<Breed>,
    /// How individuals are drawn.
    pub individuals: Individuals,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LibraryFile {
    individuals: Individuals,
    breeds: BTreeMap<String, BreedEntry>,
}

/// 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> u32 {
    text[..at.min(text.len())].bytes().filter(|&b| b == b'\n').count() as u32 + 1
}

impl BreedLibrary {
    /// The bundled library.
    pub fn bundled() -> Result<Self> {
        Self::parse(BUNDLED, Path::new("assets/model/breeds.toml"))
    }

    /// Reads and parses the breed file at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, e.to_string()))?;
        Self::parse(&text, path)
    }

    /// Parses a breed file; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self> {
        let file: LibraryFile = toml::from_str(text).map_err(|e| {
            let msg = e.message().to_string();
            match e.span() {
                Some(span) => Error::line(path, line_of(text, span.start), msg),
                None => Error::file(path, msg),
            }
        })?;
        let line_for = |name: &str| text.find(&format!("[breeds.{name}]")).map(|at| line_of(text, at)).unwrap_or(0);
        if file.breeds.is_empty() {
            return Err(Error::file(path, "no breeds"));
        }
        let ind = &file.individuals;
        if ind.per_breed > 1000
            || !(0.0..0.5).contains(&ind.height_spread)
            || !(0.0..0.5).contains(&ind.proportion_spread)
            || !(0.0..0.5).contains(&ind.ear_spread)
        {
            return Err(Error::file(path, "[individuals]: per_breed must be at most 1000 and spreads in [0, 0.5)"));
        }
        let mut breeds = Vec::new();
        for (name, entry) in file.breeds {
            let mean = entry.proportions();
            for (k, v) in mean.values().iter().enumerate() {
                let (lo, hi) = RANGES[k];
                if !(lo..=hi).contains(v) {
                    return Err(Error::line(
                        path,
                        line_for(&name),
                        format!("breed {name}: {} = {v} is outside the plausible range [{lo}, {hi}]", PARAMETERS[k]),
                    ));
                }
            }
            if entry.coats.is_empty() {
                return Err(Error::line(path, line_for(&name), format!("breed {name}: no coats")));
            }
            for c in &entry.coats {
                if super::coat::coat(c).is_none() {
                    return Err(Error::line(path, line_for(&name), format!("breed {name}: unknown coat \"{c}\"")));
                }
            }
            breeds.push(Breed { name, group: entry.group, mean, coats: entry.coats });
        }
        Ok(Self { breeds, individuals: file.individuals })
    }

    /// The breed called `name`.
    pub fn breed(&self, name: &str) -> Option<&Breed> {
        self.breeds.iter().find(|b| b.name == name)
    }

    /// Every breed's mean followed by its drawn individuals, breed by breed: the training set of
    /// the shape space. Deterministic in the library's seed.
    pub fn individuals(&self) -> Vec<(usize, Proportions)> {
        let ind = &self.individuals;
        let mut out = Vec::new();
        for (b, breed) in self.breeds.iter().enumerate() {
            out.push((b, breed.mean.clone()));
            for i in 0..ind.per_breed {
                let mut rng =
                    Pcg64::seed_from_u64(ind.seed ^ ((b as u64) << 32) ^ (i as u64).wrapping_mul(0x9e37_79b9));
                let mut v = breed.mean.values();
                for (k, x) in v.iter_mut().enumerate() {
                    let z = truncated_normal(&mut rng, 2.5);
                    *x = match PARAMETERS[k] {
                        "height" => *x * (1.0 + ind.height_spread * z),
                        "ear_droop" | "tail_carriage" | "tail_curl" | "stop" | "tuck_up" => *x + ind.ear_spread * z,
                        _ => *x * (1.0 + ind.proportion_spread * z),
                    };
                    *x = x.clamp(RANGES[k].0, RANGES[k].1);
                }
                out.push((b, Proportions::from_values(v)));
            }
        }
        out
    }
}

/// A standard normal variate truncated to \[-limit, limit\] (redrawn outside).
fn truncated_normal(rng: &mut Pcg64, limit: f32) -> f32 {
    loop {
        let z = standard_normal(rng);
        if z.abs() <= limit {
            return z;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_library_spans_real_morphology() {
        let lib = BreedLibrary::bundled().unwrap();
        assert!(lib.breeds.len() >= 16);
        for name in ["greyhound", "dachshund", "english_bulldog", "chihuahua", "great_dane", "siberian_husky", "pug"] {
            assert!(lib.breed(name).is_some(), "{name}");
        }
        let groups: std::collections::HashSet<_> = lib.breeds.iter().map(|b| b.group.as_str()).collect();
        for g in
            ["sighthound", "molosser", "toy", "giant", "spitz", "retriever", "shepherd", "brachycephalic", "terrier"]
        {
            assert!(groups.contains(g), "{g}");
        }
        // The extremes the shape space must cover.
        let d = lib.breed("dachshund").unwrap();
        let g = lib.breed("greyhound").unwrap();
        assert!(d.mean.length > 1.8 && d.mean.leg < 0.35 && g.mean.leg > 0.55 && g.mean.tuck_up > 0.8);
        assert!(lib.breed("pug").unwrap().mean.muzzle < 0.15);
    }

    #[test]
    fn individuals_are_deterministic_varied_and_plausible() {
        let lib = BreedLibrary::bundled().unwrap();
        let a = lib.individuals();
        assert_eq!(a, lib.individuals());
        assert_eq!(a.len(), lib.breeds.len() * (1 + lib.individuals.per_breed));
        for (b, p) in &a {
            for (k, v) in p.values().iter().enumerate() {
                assert!((RANGES[k].0..=RANGES[k].1).contains(v), "{} {}", lib.breeds[*b].name, PARAMETERS[k]);
            }
        }
        // Individuals of a breed differ from each other and stay near their breed.
        let labs: Vec<_> = a.iter().filter(|(b, _)| lib.breeds[*b].name == "labrador_retriever").collect();
        assert!(labs[1].1 != labs[2].1);
        for (_, p) in &labs {
            assert!((p.height / 0.57 - 1.0).abs() < 0.13);
        }
    }

    #[test]
    fn bad_files_name_the_line() {
        let bad = BUNDLED.replace("height = 0.71", "height = 7.1");
        let e = BreedLibrary::parse(&bad, Path::new("b.toml")).unwrap_err().to_string();
        assert!(e.starts_with("b.toml:") && e.contains("greyhound") && e.contains("height"), "{e}");
        let bad = BUNDLED.replace("leg = 0.58", "leg = \"long\"");
        let e = BreedLibrary::parse(&bad, Path::new("b.toml")).unwrap_err().to_string();
        let line = BUNDLED.lines().position(|l| l == "leg = 0.58").unwrap() + 1;
        assert!(e.starts_with(&format!("b.toml:{line}:")), "{e}");
        let bad = BUNDLED.replace("coats = [\"dalmatian\"]", "coats = [\"tartan\"]");
        assert!(BreedLibrary::parse(&bad, Path::new("b.toml")).unwrap_err().to_string().contains("tartan"));
        assert!(!e.contains('\n'));
    }
}
