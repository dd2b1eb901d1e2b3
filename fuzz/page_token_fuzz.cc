// libFuzzer target: ListJobs page tokens are client input. Decoding any
// string must either fail cleanly (kInvalidArgument) or give a cursor that
// encodes back to a token decoding to the same cursor.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "server/store/page_token.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 8) return 0;
  uint64_t fingerprint = 0;
  for (int i = 0; i < 8; ++i) fingerprint = (fingerprint << 8) | data[i];
  const std::string token(reinterpret_cast<const char*>(data + 8), size - 8);
  hxdem::Result<hxdem::server::PageCursor> cursor = hxdem::server::DecodePageToken(token, fingerprint);
  if (!cursor.ok()) {
    if (cursor.status().code() != hxdem::Status::Code::kInvalidArgument) std::abort();
    if (cursor.status().message().empty()) std::abort();
    return 0;
  }
  const std::string again = hxdem::server::EncodePageToken(cursor.value(), fingerprint);
  hxdem::Result<hxdem::server::PageCursor> round = hxdem::server::DecodePageToken(again, fingerprint);
  if (!round.ok() || round->created_ms != cursor->created_ms || round->seq != cursor->seq) std::abort();
  if (hxdem::server::DecodePageToken(again, fingerprint ^ 1).ok()) std::abort();  // another filter
  return 0;
}
