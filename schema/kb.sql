-- semloc knowledge base: the fixed tables of schema version 3.
--
-- Version history: 1 = facts only; 2 adds semloc_rules (stored rule
-- programs); 3 lets relation_columns.type be 'unsigned'. An older file
-- opened for writing is upgraded in place (semloc_rules created,
-- relation_columns rebuilt with the new CHECK, schema_version set to 3);
-- read-only it is read as it is (a version-1 file as a KB without rules).
--
-- A knowledge base is one SQLite file. Besides these tables, every declared
-- relation R is stored in its own table named "rel_R" (see kb/README.md;
-- "rel_R_2", "rel_R_3", ... when a table of that name up to ASCII case is
-- there already, as for relations "edge" and "Edge"; relations.table_name
-- says which): one column per attribute, named after it (attribute names of
-- one relation must differ in more than case), typed INTEGER for symbol and
-- number columns (unsigned ones hold their bits as a signed integer) and
-- REAL for float columns, with UNIQUE over all columns
-- (set semantics) and rowid order = insertion order. semloc_kb embeds this
-- file when it is built; `semloc kb init` runs it in one transaction.

-- Key/value facts about the file. 'schema_version' is the version of this
-- layout; a semloc refuses files whose version is newer than it knows.
CREATE TABLE meta (
  key   TEXT PRIMARY KEY,
  value TEXT NOT NULL
);
INSERT INTO meta (key, value) VALUES ('schema_version', '3');
INSERT INTO meta (key, value) VALUES ('application', 'semloc');

-- Relation declarations, in declaration order (position).
CREATE TABLE relations (
  name       TEXT PRIMARY KEY,
  position   INTEGER NOT NULL UNIQUE,
  arity      INTEGER NOT NULL CHECK (arity >= 0 AND arity <= 32),
  table_name TEXT NOT NULL UNIQUE
);

-- The typed attributes of each relation, one row per column.
CREATE TABLE relation_columns (
  relation TEXT NOT NULL REFERENCES relations (name) ON DELETE CASCADE,
  position INTEGER NOT NULL,
  name     TEXT NOT NULL,
  type     TEXT NOT NULL CHECK (type IN ('symbol', 'number', 'float', 'unsigned')),
  PRIMARY KEY (relation, position)
);

-- Interned symbols: relation tables hold symbol ids, this table their text.
-- Ids are dense (0, 1, 2, ...) in first-seen order, so interning the texts
-- in id order rebuilds the same in-memory SymbolTable.
CREATE TABLE symbols (
  id   INTEGER PRIMARY KEY CHECK (id >= 0),
  text TEXT NOT NULL UNIQUE
);

-- Reserved for the rule engine's provenance (not written: semloc explain --kb
-- recomputes derivations from semloc_rules, so they never go stale):
-- one row per derived tuple, naming the rule that derived it (its source
-- text and location) and its premises as a JSON array of
-- {"relation": name, "row": rowid} objects, so that `semloc explain` can
-- rebuild proof trees from a saved knowledge base.
CREATE TABLE provenance (
  id       INTEGER PRIMARY KEY,
  relation TEXT NOT NULL,
  row      INTEGER NOT NULL,
  rule     TEXT NOT NULL,
  location TEXT NOT NULL DEFAULT '',
  premises TEXT NOT NULL DEFAULT '[]'
);
CREATE INDEX provenance_tuple ON provenance (relation, row);

-- Rule programs stored with the facts (schema version 2), in load order
-- (position). `origin` is the path the program was loaded from (unique:
-- loading the same path again replaces its text); `text` its source;
-- `includes` a JSON object {path: text} of every file it .include's, so the
-- program evaluates from the file alone. Derived tuples are never stored:
-- rules/knowledge_base.h evaluates these programs over the facts on demand.
CREATE TABLE semloc_rules (
  position INTEGER PRIMARY KEY,
  origin   TEXT NOT NULL UNIQUE,
  text     TEXT NOT NULL,
  includes TEXT NOT NULL DEFAULT '{}'
);
