#include "bench/bed_file.h"

#include <fstream>
#include <sstream>
#include <unordered_set>

namespace hxdem::bench {

Result<std::vector<Sphere>> ReadBedFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::NotFound("bed file '" + path + "': cannot be opened");
  std::vector<Sphere> out;
  std::unordered_set<int64_t> ids;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    Sphere s;
    std::string extra;
    if (!(fields >> s.id >> s.x[0] >> s.x[1] >> s.x[2] >> s.radius) || (fields >> extra)) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) +
                                     ": expected 'id x y z radius' (five numbers), got '" + line + "'");
    }
    if (!ids.insert(s.id).second) {
      return Status::InvalidArgument(path + ":" + std::to_string(number) + ": sphere id " +
                                     std::to_string(s.id) + " appears twice");
    }
    out.push_back(s);
  }
  if (in.bad()) return Status::Internal("bed file '" + path + "': read error");
  if (out.empty()) return Status::InvalidArgument("bed file '" + path + "': no spheres in it");
  return out;
}

}  // namespace hxdem::bench
