// The job store's schema and its migrations.
//
// The schema version lives in PRAGMA user_version; PRAGMA application_id marks
// the file as an hxdem job store so a stray SQLite file is never "migrated".
// Each migration is a list of SQL steps applied in one BEGIN IMMEDIATE
// transaction together with the user_version bump, so a crash mid-migration
// leaves the file at the previous version, and two processes opening an old
// file at once migrate it exactly once.
//
// To change the schema: append a Migration to kMigrations in schema.cc; never
// edit one that has shipped.
#pragma once

#include <cstdint>

#include "hxdem/common/status.h"

namespace hxdem::server {

class SqliteDb;

// 'HXJS' in ASCII: the PRAGMA application_id of every job store.
inline constexpr int32_t kJobStoreApplicationId = 0x48584A53;

// The newest schema version this build knows (the number of migrations).
int LatestSchemaVersion();

// Brings `db` from its user_version up to LatestSchemaVersion().
// kFailedPrecondition for a file newer than this build or not a job store;
// kInternal for SQLite failures (the file is then left at the last version reached).
Status MigrateToLatest(SqliteDb* db);

}  // namespace hxdem::server
