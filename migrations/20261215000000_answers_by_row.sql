-- Answers stored as they are served, and lists from summary columns only
-- (SQLite and PostgreSQL alike).
--
-- A ranking's answer is kept cut around its rows: the text before them
-- (result_head, ending with the list's "["), the text after them
-- (result_tail, starting with its "]"), how many there are (result_rows),
-- and each row's text in result_rows, so that a page of it is read without
-- the rest. An evaluation's answer stays whole in jobs.result. A ranking
-- stored whole by an earlier version keeps its result (result_rows NULL)
-- and is cut when it is read: nothing already stored is rewritten here.
ALTER TABLE jobs ADD COLUMN result_head TEXT;
ALTER TABLE jobs ADD COLUMN result_tail TEXT;
ALTER TABLE jobs ADD COLUMN result_rows BIGINT;

CREATE TABLE result_rows (
    job_id TEXT NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    seq    BIGINT NOT NULL,
    -- One row of the ranking, its JSON text as served.
    body   TEXT NOT NULL,
    PRIMARY KEY (job_id, seq)
);

-- The list's order, newest first: read from this index, without sorting
-- (and so reading) every job.
CREATE INDEX jobs_by_creation ON jobs (created_at, id);
