// The XDMF 3 sidecar of a result file, so ParaView opens the particle data
// of results.h5 directly with its default XDMF 3 readers (Xdmf3ReaderS/T,
// which paraview.simple.OpenDataFile picks): a temporal collection with one
// step per snapshot, each a spatial collection of
//   "particles"  every particle as a Polyvertex point with id, tracer (1 for
//                the tracer layer), radius and velocity (physical, m/s);
//   "exchanger"  the tubes (cylinders over the depth) and the side walls as a
//                small inline quadrilateral mesh.
// The heavy data stay in the HDF5 file; the sidecar only points at its
// datasets (layout in results_h5.h). Check with
//   pvpython -c "from paraview.simple import *; r = OpenDataFile('/abs/results.xmf'); ..."
// (docs/reproduction.md gives the full command).
#pragma once

#include <string>

#include "hxdem/common/status.h"
#include "hxdem/study.h"

namespace hxdem::server {

// The XDMF document text for `r` written to `h5_filename` by WriteResultsH5.
// REQUIRES: h5_filename is relative to the directory of the .xmf (normally
// just "results.h5"), so the pair can be moved or downloaded together.
std::string XdmfDocument(const StudyResult& r, const StudyConfig& c, const std::string& h5_filename);

// Writes XdmfDocument(r, c, h5_filename) to `xmf_path` atomically. Rejects an
// empty or absolute h5_filename.
Status WriteXdmf(const StudyResult& r, const StudyConfig& c, const std::string& h5_filename,
                 const std::string& xmf_path);

}  // namespace hxdem::server
