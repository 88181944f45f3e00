//! Opening the queue database, chosen by its URL: an embedded SQLite file (WAL mode, one
//! writer connection, a read pool) or a shared PostgreSQL server (one pool). Both are reached
//! through sqlx's `Any` driver, so the queue's statements are one code path; what differs is
//! in [`crate::dialect`]. A PostgreSQL server that cannot be reached yet (starting with the
//! service, restarting) is waited for, for a bounded time.

use crate::dialect::{Backend, Dialect};
use crate::error::QueueError;
use crate::outage::retry_pause;
use sqlx::any::{AnyConnectOptions, AnyPoolOptions};
use sqlx::pool::PoolOptions;
use sqlx::sqlite::SqliteConnectOptions;
use sqlx::{Any, AnyConnection, AnyPool, ConnectOptions, Connection, Executor, Transaction};
use std::str::FromStr;
use std::time::{Duration, Instant};

/// How long a connection waits for another process's write lock before giving up (SQLite).
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(30);
/// Connections in the SQLite read pool.
pub const READ_CONNECTIONS: u32 = 8;
/// Connections a process keeps to a PostgreSQL server: enough for a pool's slots and the
/// HTTP handlers, few enough that dozens of worker processes fit the server's limit (100 by
/// default).
pub const POSTGRES_CONNECTIONS: u32 = 10;
/// How long a caller waits for a free connection of a pool.
const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(60);
/// How long [`Database::open`] waits for a PostgreSQL server that cannot be reached yet.
pub const DEFAULT_CONNECT_WAIT: Duration = Duration::from_secs(60);
/// Pause after the first failed attempt to reach a PostgreSQL server; doubled per further
/// attempt, up to [`crate::outage::MAX_RETRY_PAUSE`].
const FIRST_CONNECT_PAUSE: Duration = Duration::from_millis(100);
/// The least time an attempt to connect is given, even when the wait is (nearly) over.
const MIN_CONNECT_ATTEMPT: Duration = Duration::from_secs(1);

/// The queue's connections. On SQLite every write goes through the single `writer`
/// connection (SQLite allows one writer at a time; queueing writers in the pool instead of in
/// SQLite's lock keeps "database is locked" away) and reads use a separate pool that WAL lets
/// run beside the writer. On Postgres both are the same pool.
#[derive(Clone, Debug)]
pub struct Database {
    backend: Backend,
    url: String,
    writer: AnyPool,
    reader: AnyPool,
}

/// `url` as it may be shown in logs and messages: a password in it replaced by `***`.
pub fn redacted(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else { return url.to_owned() };
    let Some((user_info, host)) = rest.rsplit_once('@') else { return url.to_owned() };
    match user_info.split_once(':') {
        Some((user, _)) => format!("{scheme}://{user}:***@{host}"),
        None => url.to_owned(),
    }
}

/// Where a URL points.
#[derive(Debug)]
enum Target {
    Sqlite(Box<SqliteConnectOptions>),
    Postgres(AnyConnectOptions),
}

/// Parses `url`: `postgres://…` / `postgresql://…`, or `sqlite://path`, `sqlite:path` or a
/// plain file path. In-memory SQLite databases are refused because the writer and the readers
/// must see the same file.
fn target(url: &str) -> Result<Target, QueueError> {
    let invalid = |message: &str| QueueError::InvalidUrl { url: redacted(url), message: message.into() };
    if url.is_empty() {
        return Err(invalid("the URL is empty"));
    }
    if url.starts_with("postgres://") || url.starts_with("postgresql://") {
        let options = AnyConnectOptions::from_str(url).map_err(|e| invalid(&e.to_string()))?;
        return Ok(Target::Postgres(options));
    }
    if url.contains(":memory:") || url.contains("mode=memory") {
        return Err(invalid("in-memory databases are not supported; give a file"));
    }
    let options = if url.starts_with("sqlite:") {
        SqliteConnectOptions::from_str(url).map_err(|e| invalid(&e.to_string()))?
    } else if url.contains("://") {
        return Err(invalid("only postgres:// and sqlite: URLs and file paths are supported"));
    } else {
        SqliteConnectOptions::new().filename(url)
    };
    Ok(Target::Sqlite(Box::new(options)))
}

/// The connection settings SQLite keeps per connection (the `Any` driver connects from a URL,
/// which carries none of them). The busy timeout comes first: the others may wait for a lock.
const SQLITE_SETTINGS: &str = "PRAGMA busy_timeout = 30000; PRAGMA foreign_keys = ON; \
     PRAGMA synchronous = NORMAL; PRAGMA journal_mode = WAL;";
const _: () = assert!(BUSY_TIMEOUT.as_millis() == 30_000, "SQLITE_SETTINGS repeats BUSY_TIMEOUT");

/// The connection settings of PostgreSQL: the queue's own bookkeeping (claims, heartbeats,
/// completions) commits asynchronously, without waiting for its WAL flush; what a client is
/// told is stored opens its transaction with [`Dialect::begin_durable`] instead. A crash of
/// the database server (not of a worker) may lose its last fraction of a second of commits,
/// always whole transactions: a claim or a heartbeat lost so is a lease that ends early, and a
/// lost completion leaves its job running under a lease that expires and is reclaimed, so the
/// job runs again and its result is still stored once.
const POSTGRES_SETTINGS: &str = "SET synchronous_commit = off";

/// A pool whose every new connection first runs `settings` ([`SQLITE_SETTINGS`] or some of
/// them, [`POSTGRES_SETTINGS`]).
fn pool_running(settings: &'static str) -> PoolOptions<Any> {
    AnyPoolOptions::new().acquire_timeout(ACQUIRE_TIMEOUT).after_connect(move |connection, _| {
        Box::pin(async move {
            connection.execute(settings).await?;
            Ok(())
        })
    })
}

/// The `Any` options of SQLite `options` (the driver connects from a URL).
fn any_options(options: &SqliteConnectOptions) -> Result<AnyConnectOptions, QueueError> {
    Ok(AnyConnectOptions::from_url(&options.to_url_lossy())?)
}

/// Waits until the PostgreSQL server of `options` accepts a connection, for about `wait`:
/// while it cannot be reached ([`QueueError::is_busy`]: refused, unreachable, starting up, out
/// of connection slots) it is tried again with backoff, logging the first failure and, once
/// it answers, how long that took; any other error (a wrong password, no such database) is
/// returned at once, and after `wait` [`QueueError::Unreachable`].
async fn wait_for_server(url: &str, options: &AnyConnectOptions, wait: Duration) -> Result<(), QueueError> {
    let start = Instant::now();
    let mut failures = 0;
    loop {
        let limit = wait.saturating_sub(start.elapsed()).max(MIN_CONNECT_ATTEMPT);
        let error = match tokio::time::timeout(limit, AnyConnection::connect_with(options)).await {
            Ok(Ok(connection)) => {
                let _ = connection.close().await;
                if failures > 0 {
                    tracing::info!(
                        "reached the database at {} after {:.1} s",
                        redacted(url),
                        start.elapsed().as_secs_f64()
                    );
                }
                return Ok(());
            }
            Ok(Err(error)) => QueueError::from(error),
            Err(_) => {
                return Err(QueueError::Unreachable { waited: wait, error: format!("no answer within {limit:?}") })
            }
        };
        if !error.is_busy() {
            return Err(error);
        }
        let elapsed = start.elapsed();
        if elapsed >= wait {
            return Err(QueueError::Unreachable { waited: wait, error: error.to_string() });
        }
        failures += 1;
        if failures == 1 {
            tracing::warn!(
                "cannot reach the database at {} ({error}); retrying with backoff for up to {wait:?}",
                redacted(url)
            );
        } else {
            tracing::debug!("the database is still out of reach: {error}");
        }
        tokio::time::sleep(retry_pause(FIRST_CONNECT_PAUSE, failures).min(wait - elapsed)).await;
    }
}

impl Database {
    /// Opens (creating if needed) the database at `url` and applies the embedded migrations
    /// of its backend; waits up to [`DEFAULT_CONNECT_WAIT`] for a PostgreSQL server that
    /// cannot be reached yet.
    pub async fn open(url: &str) -> Result<Self, QueueError> {
        Self::open_waiting(url, DEFAULT_CONNECT_WAIT).await
    }

    /// [`Database::open`], waiting up to `wait` for a PostgreSQL server that cannot be reached
    /// yet (see [`QueueError::Unreachable`]); a SQLite file is opened at once.
    pub async fn open_waiting(url: &str, wait: Duration) -> Result<Self, QueueError> {
        sqlx::any::install_default_drivers();
        match target(url)? {
            Target::Postgres(options) => {
                wait_for_server(url, &options, wait).await?;
                let pool =
                    pool_running(POSTGRES_SETTINGS).max_connections(POSTGRES_CONNECTIONS).connect_with(options).await?;
                migrate(Backend::Postgres, &pool).await?;
                Ok(Self { backend: Backend::Postgres, url: url.to_owned(), writer: pool.clone(), reader: pool })
            }
            Target::Sqlite(options) => {
                let options = any_options(&options.create_if_missing(true))?;
                let writer = pool_running(SQLITE_SETTINGS)
                    .max_connections(1)
                    .min_connections(1)
                    .connect_with(options.clone())
                    .await?;
                migrate(Backend::Sqlite, &writer).await?;
                let reader =
                    pool_running(SQLITE_SETTINGS).max_connections(READ_CONNECTIONS).connect_with(options).await?;
                Ok(Self { backend: Backend::Sqlite, url: url.to_owned(), writer, reader })
            }
        }
    }

    /// Opens the existing SQLite file at `path` read only: no migrations, nothing created,
    /// every write through it fails. For commands that only look (`dim view`).
    pub async fn open_read_only(path: &std::path::Path) -> Result<Self, QueueError> {
        sqlx::any::install_default_drivers();
        let options = any_options(&SqliteConnectOptions::new().filename(path).read_only(true))?;
        let reader = pool_running("PRAGMA busy_timeout = 30000;")
            .max_connections(READ_CONNECTIONS)
            .connect_with(options)
            .await?;
        let url = path.display().to_string();
        Ok(Self { backend: Backend::Sqlite, url, writer: reader.clone(), reader })
    }

    /// Which database this is.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The URL it was opened with.
    pub fn url(&self) -> &str {
        &self.url
    }

    pub(crate) fn dialect(&self) -> &'static Dialect {
        self.backend.dialect()
    }

    /// The write connection(s).
    pub(crate) fn writer(&self) -> &AnyPool {
        &self.writer
    }

    /// Begins a write transaction the backend's way ([`Dialect::begin_write`]).
    pub(crate) async fn begin_write(&self) -> Result<Transaction<'static, Any>, QueueError> {
        Ok(self.writer.begin_with(self.dialect().begin_write).await?)
    }

    /// Begins a write transaction that is durable once committed ([`Dialect::begin_durable`]).
    pub(crate) async fn begin_durable(&self) -> Result<Transaction<'static, Any>, QueueError> {
        Ok(self.writer.begin_with(self.dialect().begin_durable).await?)
    }

    /// The read pool, also for read-only inspection by tools and tests.
    pub fn reader(&self) -> &AnyPool {
        &self.reader
    }

    /// Closes all connections.
    pub async fn close(&self) {
        self.writer.close().await;
        self.reader.close().await;
    }
}

/// Runs the backend's migrations (`migrations/sqlite`, `migrations/postgres`). On Postgres
/// sqlx holds an advisory lock while migrating, so processes starting at once take turns.
/// SQLite has no migration lock: several processes starting at once on a file can race to
/// apply the same migration; the loser's attempt fails and a second run finds it applied, so
/// this tries a few times. A SQLite migration that manages its own transaction (a table
/// rebuild, `-- no-transaction`) leaves it open when it fails half way, so a failed attempt
/// first rolls back whatever the connection still holds and restores its foreign keys.
async fn migrate(backend: Backend, pool: &AnyPool) -> Result<(), QueueError> {
    let migrator = match backend {
        Backend::Sqlite => sqlx::migrate!("../migrations/sqlite"),
        Backend::Postgres => sqlx::migrate!("../migrations/postgres"),
    };
    let mut attempt = 0;
    loop {
        let migrated = migrator.run(pool).await;
        if migrated.is_err() && backend == Backend::Sqlite {
            // The SQLite writer pool is one connection, the one that migrated. "No transaction
            // is active" when the failure left none open: nothing to undo.
            let _ = sqlx::query("ROLLBACK").execute(pool).await;
            sqlx::query("PRAGMA foreign_keys = ON").execute(pool).await?;
        }
        match migrated {
            Ok(()) => return Ok(()),
            Err(error) if attempt < 3 => {
                tracing::debug!("migration attempt {attempt} failed ({error}); retrying");
                attempt += 1;
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            Err(error) => return Err(error.into()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_choose_the_backend_and_memory_and_foreign_urls_are_refused() {
        assert!(matches!(target("sqlite::memory:"), Err(QueueError::InvalidUrl { .. })));
        assert!(matches!(target("mysql://x/y"), Err(QueueError::InvalidUrl { .. })));
        assert!(matches!(target(""), Err(QueueError::InvalidUrl { .. })));
        assert!(matches!(target("sqlite://some/file.db"), Ok(Target::Sqlite(_))));
        assert!(matches!(target("some/file.db"), Ok(Target::Sqlite(_))));
        assert!(matches!(target("postgres://dim:secret@db.example:5432/dim"), Ok(Target::Postgres(_))));
        assert!(matches!(target("postgresql://db.example/dim"), Ok(Target::Postgres(_))));
        assert_eq!(redacted("postgres://dim:secret@db:5432/dim"), "postgres://dim:***@db:5432/dim");
        assert_eq!(redacted("sqlite://some/file.db"), "sqlite://some/file.db");
        let bad_port = target("postgres://db.example:port/dim").unwrap_err().to_string();
        assert!(bad_port.contains("invalid database URL"), "{bad_port}");
    }

    /// On Postgres the bookkeeping commits asynchronously and a durable transaction does not.
    #[tokio::test]
    async fn only_durable_transactions_wait_for_their_wal_flush_on_postgres() {
        let Ok(url) = std::env::var("DIM_TEST_POSTGRES_URL") else {
            eprintln!("DIM_TEST_POSTGRES_URL is not set: the PostgreSQL variant did not run");
            return;
        };
        let db = Database::open(&url).await.unwrap();
        let show = "SHOW synchronous_commit";
        let bookkeeping: String = sqlx::query_scalar(show).fetch_one(db.writer()).await.unwrap();
        assert_eq!(bookkeeping, "off");
        let mut durable = db.begin_durable().await.unwrap();
        let inside: String = sqlx::query_scalar(show).fetch_one(&mut *durable).await.unwrap();
        assert_eq!(inside, "on");
        durable.rollback().await.unwrap();
        let mut write = db.begin_write().await.unwrap();
        let after: String = sqlx::query_scalar(show).fetch_one(&mut *write).await.unwrap();
        assert_eq!(after, "off");
        write.rollback().await.unwrap();
        db.close().await;
    }
}
