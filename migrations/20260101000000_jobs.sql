-- The job store (SQLite and PostgreSQL alike: portable types only, times
-- in milliseconds since the Unix epoch, ids as text).

-- One row per accepted job.
CREATE TABLE jobs (
    id              TEXT PRIMARY KEY,
    kind            TEXT NOT NULL,
    -- The request as accepted (JSON text); the worker validates it again.
    request         TEXT NOT NULL,
    -- The client's Idempotency-Key, if any: one job per key.
    idempotency_key TEXT UNIQUE,
    -- queued | running | succeeded | failed | cancelled
    status          TEXT NOT NULL,
    -- Configurations to score, and those scored by completed chunks.
    total           BIGINT NOT NULL,
    done            BIGINT NOT NULL DEFAULT 0,
    chunk_count     BIGINT NOT NULL,
    -- The answer (JSON text) once succeeded; the reason once failed.
    result          TEXT,
    error           TEXT,
    created_at      BIGINT NOT NULL,
    started_at      BIGINT,
    finished_at     BIGINT
);

CREATE INDEX jobs_by_status ON jobs (status, created_at);
CREATE INDEX jobs_by_finish ON jobs (finished_at);

-- The job's units of work: a range of the sweep's assignments each, leased
-- to one worker at a time; a completed chunk holds its result once.
CREATE TABLE chunks (
    job_id      TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    seq         BIGINT NOT NULL,
    range_start BIGINT NOT NULL,
    range_end   BIGINT NOT NULL,
    -- pending | leased | done | failed
    status      TEXT NOT NULL,
    -- The current lease: a token that changes with every claim, its
    -- holder and its expiry.
    lease       TEXT,
    owner       TEXT,
    lease_until BIGINT,
    attempts    BIGINT NOT NULL DEFAULT 0,
    -- Configurations scored and the serialised partial result, once done.
    evaluated   BIGINT,
    result      TEXT,
    error       TEXT,
    PRIMARY KEY (job_id, seq)
);

CREATE INDEX chunks_by_status ON chunks (status, job_id, seq);
CREATE INDEX chunks_by_lease ON chunks (status, lease_until);
