# slb_store: the SQLite database of a study (schema v4, SCHEMA.md) and the sample Recorder.
slb_add_library(NAME slb_store
  SOURCES sqlite.cc schema_sql.cc schema.cc migrate.cc verify.cc file_lock.cc records.cc database.cc
          sample_io.cc recorder.cc row_hash.cc digests.cc completeness.cc integrity.cc
  DEPS slb_common slb_model SQLite::SQLite3 xxhash::xxhash Threads::Threads)
