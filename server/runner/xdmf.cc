#include "xdmf.h"

#include <cstdio>

#include "atomic_file.h"
#include "tracer_frames.h"

namespace hxdem::server {
namespace {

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

// A reference to a whole dataset in the HDF5 file.
std::string HdfItem(const std::string& h5, const std::string& dataset, const std::string& dims,
                    const char* number_type, int precision) {
  return "<DataItem Format=\"HDF\" Dimensions=\"" + dims + "\" NumberType=\"" + number_type +
         "\" Precision=\"" + std::to_string(precision) + "\">" + h5 + ":" + dataset +
         "</DataItem>";
}

// Frame `f` of the [frames][tracers][3] position array, as a hyperslab.
std::string FrameGeometry(const std::string& h5, size_t f, size_t frames, size_t n) {
  const std::string sn = std::to_string(n);
  return "<DataItem ItemType=\"HyperSlab\" Dimensions=\"1 " + sn + " 3\" Type=\"HyperSlab\">\n"
         "            <DataItem Dimensions=\"3 3\" Format=\"XML\">" + std::to_string(f) +
         " 0 0  1 1 1  1 " + sn + " 3</DataItem>\n            " +
         HdfItem(h5, "/particles/tracers/position/value",
                 std::to_string(frames) + " " + sn + " 3", "Float", 8) +
         "\n          </DataItem>";
}

void AppendTracerLayer(std::string* x, const StudyResult& r, const std::string& h5) {
  const TracerFrames frames = BuildTracerFrames(r.patterns);
  const size_t n = frames.ids.size();
  if (frames.frames() == 0 || n == 0) return;  // an empty collection confuses readers
  const std::string sn = std::to_string(n);
  *x += "    <Grid Name=\"tracer_layer\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t f = 0; f < frames.frames(); ++f) {
    *x += "      <Grid Name=\"tracers_" + std::to_string(f) + "\" GridType=\"Uniform\">\n";
    *x += "        <Time Value=\"" + Shortest(frames.times[f]) + "\"/>\n";
    *x += "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + sn +
          "\" NodesPerElement=\"1\"/>\n";
    *x += "        <Geometry GeometryType=\"XYZ\">\n          " +
          FrameGeometry(h5, f, frames.frames(), n) + "\n        </Geometry>\n";
    *x += "        <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n          " +
          HdfItem(h5, "/particles/tracers/id", sn, "Int", 8) + "\n        </Attribute>\n";
    *x += "      </Grid>\n";
  }
  *x += "    </Grid>\n";
}

void AppendFinal(std::string* x, const StudyResult& r, const std::string& h5) {
  const size_t n = r.final_state.id.size();
  if (n == 0) return;
  const std::string sn = std::to_string(n);
  const std::string g = "/particles/final/";
  *x += "    <Grid Name=\"final_particles\" GridType=\"Uniform\">\n";
  *x += "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + sn +
        "\" NodesPerElement=\"1\"/>\n";
  *x += "      <Geometry GeometryType=\"XYZ\">\n        " +
        HdfItem(h5, g + "position", sn + " 3", "Float", 8) + "\n      </Geometry>\n";
  struct Attr {
    const char* name;
    const char* type;
    const char* dataset;
    const char* number;
    int precision;
    bool vector;
  };
  const Attr attrs[] = {{"radius", "Scalar", "radius", "Float", 8, false},
                        {"id", "Scalar", "id", "Int", 8, false},
                        {"tags", "Scalar", "tags", "UInt", 4, false},
                        {"velocity", "Vector", "velocity", "Float", 8, true}};
  for (const Attr& a : attrs) {
    *x += std::string("      <Attribute Name=\"") + a.name + "\" AttributeType=\"" + a.type +
          "\" Center=\"Node\">\n        " +
          HdfItem(h5, g + a.dataset, a.vector ? sn + " 3" : sn, a.number, a.precision) +
          "\n      </Attribute>\n";
  }
  *x += "    </Grid>\n";
}

}  // namespace

std::string XdmfDocument(const StudyResult& r, const std::string& h5_filename) {
  const std::string h5 = XmlEscape(h5_filename);
  std::string x;
  x += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n";
  x += "<!-- hxdem results: tracer-layer snapshots (time = physical time [s], K = " +
       Shortest(r.stats.time_scale) + ") and final particles; data in " + h5 + " -->\n";
  x += "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  x += "  <Domain>\n";
  AppendTracerLayer(&x, r, h5);
  AppendFinal(&x, r, h5);
  x += "  </Domain>\n";
  x += "</Xdmf>\n";
  return x;
}

Status WriteXdmf(const StudyResult& r, const std::string& h5_filename,
                 const std::string& xmf_path) {
  if (h5_filename.empty() || h5_filename.front() == '/') {
    return Status::InvalidArgument(
        "XDMF needs the HDF5 file name relative to the .xmf file (e.g. \"results.h5\"), got \"" +
        h5_filename + "\"");
  }
  return WriteFileAtomically(xmf_path, XdmfDocument(r, h5_filename));
}

}  // namespace hxdem::server
