//! Running work on a chosen number of worker threads: the one place that builds rayon pools, so
//! that `--threads N` means the same for every command.

use crate::error::{Error, Result};

/// Runs `f` on a pool of `threads` workers (at least one), or on rayon's global pool (all
/// cores) when `None`.
pub fn with_threads<T: Send>(threads: Option<usize>, f: impl FnOnce() -> T + Send) -> Result<T> {
    match threads {
        None => Ok(f()),
        Some(n) => Ok(rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build()
            .map_err(|e| Error::msg(format!("cannot start {n} threads: {e}")))?
            .install(f)),
    }
}
