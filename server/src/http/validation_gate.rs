//! Bounded concurrency for validating submissions.
//!
//! Validating a material builds its contact geometry and checks the rest state for
//! intersections: seconds of CPU for a large uploaded mesh. Each validation runs on a
//! blocking thread (never on the async workers that serve every other request), and at most
//! `slots` run at once. A request waits up to `wait` for a slot, so that a burst is absorbed;
//! past that it is refused with 503 `busy` rather than queueing without bound while holding
//! its connection and its body (up to 8 MiB) in memory.

use super::error::ApiError;
use axum::http::StatusCode;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::Semaphore;

/// How long a submission waits for a validation slot by default before 503 `busy`.
pub const DEFAULT_VALIDATION_WAIT: Duration = Duration::from_secs(10);

/// At most `slots` validations at once, shared by every handler (cheap to clone).
#[derive(Debug, Clone)]
pub struct ValidationGate {
    slots: Arc<Semaphore>,
    size: usize,
    wait: Duration,
}

impl ValidationGate {
    /// A gate of `slots` (at least 1) concurrent validations; a request waits at most `wait`.
    pub fn new(slots: usize, wait: Duration) -> Self {
        let size = slots.max(1);
        Self { slots: Arc::new(Semaphore::new(size)), size, wait }
    }

    /// Runs `work` on a blocking thread once a slot is free. The slot is held until `work`
    /// returns, even if the request is dropped meanwhile (the thread cannot be stopped).
    /// 503 `busy` when no slot frees within the wait; 500 when `work` panics.
    pub async fn run<T, F>(&self, work: F) -> Result<T, ApiError>
    where
        T: Send + 'static,
        F: FnOnce() -> T + Send + 'static,
    {
        let permit = match tokio::time::timeout(self.wait, self.slots.clone().acquire_owned()).await {
            Ok(Ok(permit)) => permit,
            Ok(Err(_closed)) => {
                return Err(ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "busy", "the server is shutting down"))
            }
            Err(_elapsed) => {
                return Err(ApiError::new(
                    StatusCode::SERVICE_UNAVAILABLE,
                    "busy",
                    format!(
                        "all {} validation slots stayed busy for {:.1} s; retry shortly",
                        self.size,
                        self.wait.as_secs_f64()
                    ),
                ))
            }
        };
        tokio::task::spawn_blocking(move || {
            let _slot = permit;
            work()
        })
        .await
        .map_err(|_| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "internal", "validation panicked"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn at_most_slots_run_at_once_and_a_long_wait_is_refused() {
        let gate = ValidationGate::new(2, Duration::from_secs(30));
        let running = Arc::new(AtomicUsize::new(0));
        let most = Arc::new(AtomicUsize::new(0));
        let tasks: Vec<_> = (0..6)
            .map(|_| {
                let (gate, running, most) = (gate.clone(), running.clone(), most.clone());
                tokio::spawn(async move {
                    gate.run(move || {
                        let now = running.fetch_add(1, Ordering::SeqCst) + 1;
                        most.fetch_max(now, Ordering::SeqCst);
                        std::thread::sleep(Duration::from_millis(40));
                        running.fetch_sub(1, Ordering::SeqCst);
                    })
                    .await
                })
            })
            .collect();
        for task in tasks {
            task.await.unwrap().unwrap();
        }
        assert_eq!(most.load(Ordering::SeqCst), 2);

        let impatient = ValidationGate::new(1, Duration::from_millis(20));
        let holder = impatient.clone();
        let slow = tokio::spawn(async move { holder.run(|| std::thread::sleep(Duration::from_millis(300))).await });
        tokio::time::sleep(Duration::from_millis(50)).await;
        let refused = impatient.run(|| ()).await.unwrap_err();
        assert_eq!((refused.status, refused.code), (StatusCode::SERVICE_UNAVAILABLE, "busy"));
        slow.await.unwrap().unwrap();
        assert_eq!(impatient.run(|| 7).await.unwrap(), 7, "the slot is free again");
        let panicked = impatient.run(|| panic!("boom")).await.unwrap_err();
        assert_eq!(panicked.status, StatusCode::INTERNAL_SERVER_ERROR);
    }
}
