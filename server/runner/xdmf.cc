#include "server/runner/xdmf.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "server/runner/atomic_file.h"

namespace hxdem::server {
namespace {

constexpr int kTubeSegments = 24;  // facets around a tube in the geometry block

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out.push_back(c);
    }
  }
  return out;
}

std::string Shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// A whole dataset of the HDF5 file.
std::string HdfItem(const std::string& h5, const std::string& dataset, const std::string& dims,
                    const char* number_type, int precision) {
  return "<DataItem Format=\"HDF\" Dimensions=\"" + dims + "\" NumberType=\"" + number_type +
         "\" Precision=\"" + std::to_string(precision) + "\">" + h5 + ":" + dataset +
         "</DataItem>";
}

// Frame `f` of a [frames][n][3] dataset. XDMF 3 names a hyperslab of heavy
// data in the data path itself, "file:/dataset|start:stride:count:space";
// ParaView's default XDMF 3 readers (Xdmf3ReaderS/T) read that form, while
// they skip an ItemType="HyperSlab" DataItem ("unrecognized array type").
std::string FrameItem(const std::string& h5, const std::string& dataset, size_t f, size_t frames,
                      size_t n) {
  const std::string sn = std::to_string(n);
  return "<DataItem Format=\"HDF\" Dimensions=\"" + sn +
         " 3\" NumberType=\"Float\" Precision=\"8\">" + h5 + ":" + dataset + "|" +
         std::to_string(f) + " 0 0:1 1 1:1 " + sn + " 3:" + std::to_string(frames) + " " + sn +
         " 3</DataItem>";
}

// The exchanger as a small surface mesh, inline: each tube a cylinder of
// kTubeSegments quadrilaterals along y over the depth, and the two side walls
// from the outlet to the inlet.
std::string ExchangerGrid(const StudyConfig& c) {
  std::vector<double> points;
  std::vector<int> quads;
  auto point = [&](double x, double y, double z) {
    points.insert(points.end(), {x, y, z});
    return static_cast<int>(points.size() / 3 - 1);
  };
  for (const TubeSpec& t : c.tubes) {
    const int base = static_cast<int>(points.size() / 3);
    for (int k = 0; k < kTubeSegments; ++k) {
      const double a = 2.0 * M_PI * k / kTubeSegments;
      point(t.x + t.radius * std::cos(a), 0.0, t.z + t.radius * std::sin(a));
      point(t.x + t.radius * std::cos(a), c.depth, t.z + t.radius * std::sin(a));
    }
    for (int k = 0; k < kTubeSegments; ++k) {
      const int k1 = (k + 1) % kTubeSegments;
      quads.insert(quads.end(), {base + 2 * k, base + 2 * k1, base + 2 * k1 + 1, base + 2 * k + 1});
    }
  }
  for (const double x : {0.0, c.width}) {
    const int a = point(x, 0.0, 0.0), b = point(x, c.depth, 0.0);
    const int d = point(x, c.depth, c.height), e = point(x, 0.0, c.height);
    quads.insert(quads.end(), {a, b, d, e});
  }
  const size_t nq = quads.size() / 4, np = points.size() / 3;
  std::string q, p;
  // Separator and number appended in turn (a const char* + std::string&&
  // here drew GCC 12's false-positive -Wrestrict).
  for (size_t i = 0; i < quads.size(); ++i) (q += i ? (i % 4 ? " " : "\n") : "") += std::to_string(quads[i]);
  for (size_t i = 0; i < points.size(); ++i) (p += i ? (i % 3 ? " " : "\n") : "") += Shortest(points[i]);
  return "        <Grid Name=\"exchanger\" GridType=\"Uniform\">\n"
         "          <Topology TopologyType=\"Quadrilateral\" NumberOfElements=\"" + std::to_string(nq) +
         "\">\n            <DataItem Format=\"XML\" Dimensions=\"" + std::to_string(nq) +
         " 4\" NumberType=\"Int\">\n" + q + "\n            </DataItem>\n          </Topology>\n"
         "          <Geometry GeometryType=\"XYZ\">\n            <DataItem Format=\"XML\" Dimensions=\"" +
         std::to_string(np) + " 3\" NumberType=\"Float\" Precision=\"8\">\n" + p +
         "\n            </DataItem>\n          </Geometry>\n        </Grid>\n";
}

// Every particle of frame `f`: positions and velocities of the snapshot,
// id, tracer flag and radius (constant over the run).
std::string ParticlesGrid(const std::string& h5, size_t f, size_t frames, size_t n) {
  const std::string sn = std::to_string(n);
  std::string x = "        <Grid Name=\"particles\" GridType=\"Uniform\">\n";
  // One vertex cell per particle. The connectivity is explicit (XDMF 3 makes
  // no cells without it); the ids 0..n-1 are exactly the point indices.
  x += "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + sn +
       "\" NodesPerElement=\"1\">\n            " + HdfItem(h5, "/particles/bed/id", sn, "Int", 8) +
       "\n          </Topology>\n";
  x += "          <Geometry GeometryType=\"XYZ\">\n            " +
       FrameItem(h5, "/particles/bed/position/value", f, frames, n) + "\n          </Geometry>\n";
  auto attribute = [&](const char* name, const char* type, const std::string& item) {
    x += std::string("          <Attribute Name=\"") + name + "\" AttributeType=\"" + type +
         "\" Center=\"Node\">\n            " + item + "\n          </Attribute>\n";
  };
  attribute("id", "Scalar", HdfItem(h5, "/particles/bed/id", sn, "Int", 8));
  attribute("tracer", "Scalar", HdfItem(h5, "/particles/bed/tracer", sn, "Int", 4));
  attribute("radius", "Scalar", HdfItem(h5, "/particles/final/radius", sn, "Float", 8));
  attribute("velocity", "Vector", FrameItem(h5, "/particles/bed/velocity/value", f, frames, n));
  x += "        </Grid>\n";
  return x;
}

}  // namespace

std::string XdmfDocument(const StudyResult& r, const StudyConfig& c, const std::string& h5_filename) {
  const std::string h5 = XmlEscape(h5_filename);
  size_t n = 0;
  for (const PatternSnapshot& s : r.patterns) n = std::max(n, s.bed_positions.size());
  const size_t frames = r.patterns.size();
  const std::string exchanger = ExchangerGrid(c);
  std::string x;
  x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  x += "<!-- hxdem results: every particle at the snapshot times (time = physical time [s], K = " +
       Shortest(r.stats.time_scale) + "; velocity physical [m/s]; tracer 1 for the tracer layer) "
       "and the exchanger (tubes, side walls); data in " + h5 + ". Open in ParaView (XDMF 3 reader). -->\n";
  x += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  x += "  <Domain>\n";
  x += "    <Grid Name=\"hxdem\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  // No snapshots (or an empty bed): the exchanger alone, at time 0.
  const size_t steps = n > 0 ? frames : 1;
  for (size_t f = 0; f < steps; ++f) {
    x += "      <Grid Name=\"frame_" + std::to_string(f) +
         "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
    x += "        <Time Value=\"" + Shortest(n > 0 ? r.patterns[f].physical_time : 0.0) + "\"/>\n";
    if (n > 0) x += ParticlesGrid(h5, f, frames, n);
    x += exchanger;
    x += "      </Grid>\n";
  }
  x += "    </Grid>\n";
  x += "  </Domain>\n";
  x += "</Xdmf>\n";
  return x;
}

Status WriteXdmf(const StudyResult& r, const StudyConfig& c, const std::string& h5_filename,
                 const std::string& xmf_path) {
  if (h5_filename.empty() || h5_filename.front() == '/') {
    return Status::InvalidArgument(
        "XDMF needs the HDF5 file name relative to the .xmf file (e.g. \"results.h5\"), got \"" +
        h5_filename + "\"");
  }
  return WriteFileAtomically(xmf_path, XdmfDocument(r, c, h5_filename));
}

}  // namespace hxdem::server
