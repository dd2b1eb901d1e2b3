// The XDMF 3 sidecar of a result file, so ParaView (and VisIt) open the
// particle data of results.h5 directly: a temporal collection of Polyvertex
// grids over the tracer-layer snapshots ("tracer_layer", with the tracer id
// as a point attribute) and the final particle state ("final_particles",
// with radius, id, tags and velocity). The heavy data stay in the HDF5 file;
// the sidecar only points at its datasets (layout in results_h5.h).
#pragma once

#include <string>

#include "hxdem/common/status.h"
#include "hxdem/study.h"

namespace hxdem::server {

// The XDMF document text for `r` written to `h5_filename` by WriteResultsH5.
// REQUIRES: h5_filename is relative to the directory of the .xmf (normally
// just "results.h5"), so the pair can be moved or downloaded together.
std::string XdmfDocument(const StudyResult& r, const std::string& h5_filename);

// Writes XdmfDocument(r, h5_filename) to `xmf_path` atomically. Rejects an
// empty or absolute h5_filename.
Status WriteXdmf(const StudyResult& r, const std::string& h5_filename,
                 const std::string& xmf_path);

}  // namespace hxdem::server
