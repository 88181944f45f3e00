//! Opening the queue database: SQLite in WAL mode, one writer connection, a read pool.

use crate::error::QueueError;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteSynchronous};
use std::str::FromStr;
use std::time::Duration;

/// How long a connection waits for another process's write lock before giving up.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(30);
/// Connections in the read pool.
pub const READ_CONNECTIONS: u32 = 8;

/// The queue's connections: every write goes through the single `writer` connection (SQLite
/// allows one writer at a time; queueing writers in the pool instead of in SQLite's lock keeps
/// "database is locked" away), reads use a separate pool that WAL lets run beside the writer.
#[derive(Clone, Debug)]
pub struct Database {
    writer: SqlitePool,
    reader: SqlitePool,
}

/// Parses `url`: `sqlite://path`, `sqlite:path` or a plain file path. In-memory databases
/// are refused because the writer and the readers must see the same file.
fn connect_options(url: &str) -> Result<SqliteConnectOptions, QueueError> {
    let invalid = |message: &str| QueueError::InvalidUrl { url: url.into(), message: message.into() };
    if url.contains(":memory:") || url.contains("mode=memory") {
        return Err(invalid("in-memory databases are not supported; give a file"));
    }
    if url.is_empty() {
        return Err(invalid("the URL is empty"));
    }
    let options = if url.starts_with("sqlite:") {
        SqliteConnectOptions::from_str(url).map_err(|e| invalid(&e.to_string()))?
    } else if url.contains("://") {
        return Err(invalid("only sqlite: URLs and file paths are supported"));
    } else {
        SqliteConnectOptions::new().filename(url)
    };
    Ok(options
        .create_if_missing(true)
        .journal_mode(SqliteJournalMode::Wal)
        .synchronous(SqliteSynchronous::Normal)
        .busy_timeout(BUSY_TIMEOUT)
        .foreign_keys(true))
}

impl Database {
    /// Opens (creating if needed) the database at `url` and applies the embedded migrations.
    pub async fn open(url: &str) -> Result<Self, QueueError> {
        let options = connect_options(url)?;
        let writer = SqlitePoolOptions::new()
            .max_connections(1)
            .min_connections(1)
            .acquire_timeout(Duration::from_secs(60))
            .connect_with(options.clone())
            .await?;
        migrate(&writer).await?;
        let reader = SqlitePoolOptions::new()
            .max_connections(READ_CONNECTIONS)
            .acquire_timeout(Duration::from_secs(60))
            .connect_with(options)
            .await?;
        Ok(Self { writer, reader })
    }

    /// Opens the existing database file at `path` read only: no migrations, nothing created,
    /// every write through it fails. For commands that only look (`dim view`).
    pub async fn open_read_only(path: &std::path::Path) -> Result<Self, QueueError> {
        let options = SqliteConnectOptions::new().filename(path).read_only(true).busy_timeout(BUSY_TIMEOUT);
        let reader = SqlitePoolOptions::new()
            .max_connections(READ_CONNECTIONS)
            .acquire_timeout(Duration::from_secs(60))
            .connect_with(options)
            .await?;
        Ok(Self { writer: reader.clone(), reader })
    }

    /// The single write connection.
    pub(crate) fn writer(&self) -> &SqlitePool {
        &self.writer
    }

    /// The read pool, also for read-only inspection by tools and tests.
    pub fn reader(&self) -> &SqlitePool {
        &self.reader
    }

    /// Closes all connections.
    pub async fn close(&self) {
        self.writer.close().await;
        self.reader.close().await;
    }
}

/// Runs the migrations in `migrations/`. Several processes starting at once on a new file can
/// race to apply the same migration (SQLite has no migration lock); the loser's attempt fails
/// and a second run finds it applied, so this tries a few times.
async fn migrate(writer: &SqlitePool) -> Result<(), QueueError> {
    let migrator = sqlx::migrate!("../migrations");
    let mut attempt = 0;
    loop {
        match migrator.run(writer).await {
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
    fn refuses_memory_and_foreign_urls() {
        assert!(matches!(connect_options("sqlite::memory:"), Err(QueueError::InvalidUrl { .. })));
        assert!(matches!(connect_options("postgres://x/y"), Err(QueueError::InvalidUrl { .. })));
        assert!(matches!(connect_options(""), Err(QueueError::InvalidUrl { .. })));
        assert!(connect_options("sqlite://some/file.db").is_ok());
        assert!(connect_options("some/file.db").is_ok());
    }
}
