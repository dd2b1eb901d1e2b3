# hxdem_store: the server's durable job store on SQLite. No protobuf, no
# engine: Status and Result<T> come from hxdem_common.
find_package(SQLite3 REQUIRED)

add_library(hxdem_store STATIC
  job_groups.cc
  job_rows.cc
  job_store.cc
  page_token.cc
  schema.cc
  sqlite_db.cc
)
# Sources include "server/store/..." from the repository root.
target_include_directories(hxdem_store PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(hxdem_store PRIVATE ${HXDEM_WARNINGS})
target_link_libraries(hxdem_store
  PUBLIC hxdem_common Threads::Threads
  PRIVATE SQLite::SQLite3
)
