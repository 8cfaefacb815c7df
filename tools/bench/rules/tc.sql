-- Transitive closure benchmark for the sqlite3 shell (tools/bench/rules/run.sh).
-- Run from the directory holding edges.tsv:  sqlite3 :memory: < tc.sql
-- UNION (not UNION ALL) gives set semantics, so cycles terminate. The edge
-- table is keyed on (x, y), which serves the join on edge.x.
CREATE TABLE edge(x INTEGER NOT NULL, y INTEGER NOT NULL, PRIMARY KEY (x, y)) WITHOUT ROWID;
.mode tabs
.import edges.tsv edge
WITH RECURSIVE path(x, y) AS (
  SELECT x, y FROM edge
  UNION
  SELECT path.x, edge.y FROM path JOIN edge ON path.y = edge.x
)
SELECT count(*) FROM path;
