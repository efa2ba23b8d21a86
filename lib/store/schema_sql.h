// The SQL text of the current schema (kSchemaVersion, SCHEMA.md), in pieces the migrations
// (migrate.h) reuses so that a migrated file and a new one have the same tables.
#pragma once

#include <string>

namespace slb::store {

/// Tables, indexes and views of a new database, as executed on creation.
const std::string& SchemaSql();
/// "CREATE TABLE <name>(...)" with the columns and constraints of `trials`.
std::string TrialsTableSql(const std::string& name);
/// The indexes of `trials`.
const char* TrialsIndexesSql();
/// The view trial_overview (it reads trials).
const char* TrialOverviewViewSql();
/// The table stream_digests (since version 3).
const char* StreamDigestsTableSql();
/// The tables stream_completeness and stream_senders (since version 4).
const char* CompletenessTablesSql();

}  // namespace slb::store
