//! Which part of a dataset one process makes: `--shard I/N` takes the ids with id % N == I.
//! On a cluster the shard comes from the job array: Slurm's `SLURM_ARRAY_TASK_ID` and
//! `SLURM_ARRAY_TASK_COUNT` (less `SLURM_ARRAY_TASK_MIN`, so `--array=1-8` works too), or a
//! Kubernetes Indexed Job's `JOB_COMPLETION_INDEX` with the count in `DYNADOG_SHARD_COUNT`
//! (Kubernetes does not pass the number of completions to the pod).

use crate::error::{Error, Result};

/// Shard `index` of `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole dataset.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N`.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || Error::msg(format!("--shard must be I/N with 0 <= I < N, got \"{s}\""));
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (i.trim().parse::<u64>().map_err(|_| bad())?, n.trim().parse::<u64>().map_err(|_| bad())?);
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// The shard given by the environment of a job array, if any.
    pub fn from_env(get: impl Fn(&str) -> Option<String>) -> Result<Option<Self>> {
        let num = |name: &str| -> Result<Option<u64>> {
            match get(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<u64>()
                    .map(Some)
                    .map_err(|_| Error::msg(format!("environment variable {name} is not a number: \"{v}\""))),
            }
        };
        let check = |index: u64, count: u64, from: &str| {
            if count == 0 || index >= count {
                Err(Error::msg(format!("{from}: shard {index} of {count} is out of range")))
            } else {
                Ok(Some(Self { index, count }))
            }
        };
        if let (Some(id), Some(count)) = (num("SLURM_ARRAY_TASK_ID")?, num("SLURM_ARRAY_TASK_COUNT")?) {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            return check(id.saturating_sub(min), count, "SLURM_ARRAY_TASK_ID");
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = num("DYNADOG_SHARD_COUNT")?.ok_or_else(|| {
                Error::msg("JOB_COMPLETION_INDEX is set but DYNADOG_SHARD_COUNT (the Job's completions) is not")
            })?;
            return check(index, count, "JOB_COMPLETION_INDEX");
        }
        Ok(None)
    }

    /// Whether sample `id` belongs to this shard.
    pub fn owns(&self, id: u64) -> bool {
        id % self.count == self.index
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_and_environment() {
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
        for bad in ["5/5", "1", "a/2", "0/0", "-1/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        assert_eq!(Shard::from_env(env(&[])).unwrap(), None);
        let slurm = Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "4")])).unwrap();
        assert_eq!(slurm, Some(Shard { index: 3, count: 4 }));
        let one_based = Shard::from_env(env(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ]))
        .unwrap();
        assert_eq!(one_based, Some(Shard { index: 3, count: 4 }));
        let k8s = Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "0"), ("DYNADOG_SHARD_COUNT", "2")])).unwrap();
        assert_eq!(k8s, Some(Shard { index: 0, count: 2 }));
        assert!(Shard::from_env(env(&[("JOB_COMPLETION_INDEX", "0")])).is_err());
        assert!(Shard::from_env(env(&[("SLURM_ARRAY_TASK_ID", "x"), ("SLURM_ARRAY_TASK_COUNT", "4")])).is_err());
        let all: Vec<u64> = (0..10).filter(|&i| Shard { index: 1, count: 3 }.owns(i)).collect();
        assert_eq!(all, vec![1, 4, 7]);
    }
}
