// Idempotency keys for SubmitJob.
#pragma once

#include <string>

namespace hxdem::cli {

// A fresh random request id, "req-" + 32 lowercase hex digits (128 bits from
// std::random_device), so that a retried submit is recognised by the server
// and two different submits never collide in practice.
std::string NewRequestId();

}  // namespace hxdem::cli
