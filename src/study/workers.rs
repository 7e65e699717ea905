//! Many runs side by side on plain threads, results in the jobs' order.
//!
//! Plain threads rather than a rayon pool: each run steps on its own world's
//! pool (`World::on_pool`), and a rayon worker that waits on another pool
//! steals from its own meanwhile, so a rayon pool of `n` workers would start
//! more than `n` runs at once.

/// `f` over every job on `threads` threads (at least one, at most one per
/// job); the results in the jobs' order. A worker that cannot be started is
/// an error; a panic in `f` is passed on.
pub fn map_ordered<T: Sync, R: Send>(
    jobs: &[T],
    threads: usize,
    f: impl Fn(&T) -> R + Sync,
) -> std::io::Result<Vec<R>> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let next = AtomicUsize::new(0);
    let worker = || {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            let Some(job) = jobs.get(i) else { break };
            done.push((i, f(job)));
        }
        done
    };
    let mut out: Vec<(usize, R)> = std::thread::scope(|sc| {
        let handles = (0..threads.clamp(1, jobs.len().max(1)))
            .map(|k| {
                std::thread::Builder::new()
                    .name(format!("terrasim-run-{k}"))
                    .spawn_scoped(sc, worker)
            })
            .collect::<std::io::Result<Vec<_>>>()?;
        Ok::<_, std::io::Error>(
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
                .collect(),
        )
    })?;
    out.sort_by_key(|(i, _)| *i);
    Ok(out.into_iter().map(|(_, r)| r).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_in_job_order_whatever_the_thread_count() {
        let jobs: Vec<u64> = (0..37).collect();
        for threads in [0, 1, 2, 3, 64] {
            let out = map_ordered(&jobs, threads, |&j| {
                // Uneven work, so the workers finish out of order.
                std::thread::sleep(std::time::Duration::from_micros((j * 7919) % 300));
                j * j
            })
            .expect("threads start");
            assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        }
        assert!(
            map_ordered(&[] as &[u8], 2, |_| 0)
                .expect("no jobs")
                .is_empty()
        );
    }

    #[test]
    fn no_more_jobs_run_at_once_than_threads() {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let (now, peak) = (AtomicUsize::new(0), AtomicUsize::new(0));
        let jobs: Vec<u32> = (0..24).collect();
        map_ordered(&jobs, 3, |_| {
            let n = now.fetch_add(1, Ordering::SeqCst) + 1;
            peak.fetch_max(n, Ordering::SeqCst);
            std::thread::sleep(std::time::Duration::from_millis(2));
            now.fetch_sub(1, Ordering::SeqCst);
        })
        .expect("threads start");
        assert!(peak.load(Ordering::SeqCst) <= 3);
    }

    #[test]
    #[should_panic(expected = "job 5 failed")]
    fn a_panic_in_a_job_reaches_the_caller() {
        let jobs: Vec<u32> = (0..8).collect();
        let _ = map_ordered(&jobs, 2, |&j| assert!(j != 5, "job 5 failed"));
    }
}
