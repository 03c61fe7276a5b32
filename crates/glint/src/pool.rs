//! The worker-thread pools of renders, tile renders and benchmarks, made in one place so
//! that every caller, the command line or a program using the library, meets the same
//! limit.

/// The most worker threads a pool starts. More threads than cores only add switching:
/// 10,000 threads turned a 0.01 s render into 70 s, and each thread costs its stack. 1024
/// is far above any core count glint runs on.
pub const MAX_THREADS: usize = 1024;

/// A pool that could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error("{0} threads asked for, at most {MAX_THREADS}")]
    TooMany(usize),
    #[error(transparent)]
    Build(#[from] rayon::ThreadPoolBuildError),
}

/// A pool of `threads` workers (`None`: one per core), at most [`MAX_THREADS`]; with
/// `ftz`, each runs with flush-to-zero and denormals-are-zero ([`crate::fp`]).
pub fn thread_pool(threads: Option<usize>, ftz: bool) -> Result<rayon::ThreadPool, PoolError> {
    if let Some(t) = threads.filter(|&t| t > MAX_THREADS) {
        return Err(PoolError::TooMany(t));
    }
    let builder = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0));
    let builder = if ftz {
        builder.start_handler(|_| {
            crate::fp::enable_ftz_daz();
        })
    } else {
        builder
    };
    Ok(builder.build()?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn more_than_the_limit_is_refused_and_the_limit_is_not() {
        let err = thread_pool(Some(MAX_THREADS + 1), false).expect_err("refused");
        assert_eq!(err.to_string(), "1025 threads asked for, at most 1024");
        assert_eq!(thread_pool(Some(2), true).expect("2 threads").current_num_threads(), 2);
    }
}
