// Opaque page tokens for JobStore::List's keyset pagination.
//
// A token names the last job of the page it ended (its created_ms and seq) plus
// a fingerprint of the filter that produced it, so the next page starts strictly
// after that job and a token replayed with a different filter is refused rather
// than silently paging through the wrong set. Tokens are hex text: opaque to
// clients, safe in URLs and proto strings, and not a promise of any format.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "hxdem/common/status.h"
#include "server/store/job_store.h"

namespace hxdem::server {

// Where the previous page stopped, in List's order (created_ms DESC, seq DESC).
struct PageCursor {
  int64_t created_ms = 0;
  int64_t seq = 0;
};

// Identifies the set a ListFilter selects (state and labels; not the page size,
// which a client may change between pages).
uint64_t FilterFingerprint(const ListFilter& filter);
// The same for JobStore::ListGroups (the owner), never equal to a job filter's.
uint64_t FilterFingerprint(const GroupListFilter& filter);

std::string EncodePageToken(const PageCursor& cursor, uint64_t filter_fingerprint);

// kInvalidArgument for a token this store did not issue, or one issued for a
// different filter.
Result<PageCursor> DecodePageToken(const std::string& token, uint64_t filter_fingerprint);

// A page request, checked: the page size resolved (0: JobStore::kDefaultPageSize;
// above JobStore::kMaxPageSize: capped) and the token, if any, decoded. The one
// rule for JobStore::List and JobStore::ListGroups; kInvalidArgument for a
// negative size or a bad token.
struct PageRequest {
  int32_t page_size = 0;
  std::optional<PageCursor> after;
};
Result<PageRequest> ResolvePageRequest(int32_t page_size, const std::string& page_token,
                                       uint64_t filter_fingerprint);

}  // namespace hxdem::server
