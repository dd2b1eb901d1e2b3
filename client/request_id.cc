#include "client/request_id.h"

#include <cstdint>
#include <random>

namespace hxdem::cli {

std::string NewRequestId() {
  static constexpr char kHex[] = "0123456789abcdef";
  std::random_device rd;
  std::string id = "req-";
  for (int i = 0; i < 4; ++i) {
    const uint32_t word = rd();
    for (int nibble = 7; nibble >= 0; --nibble) id.push_back(kHex[(word >> (4 * nibble)) & 0xf]);
  }
  return id;
}

}  // namespace hxdem::cli
