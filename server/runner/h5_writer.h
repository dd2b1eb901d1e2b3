// A thin writer over the HDF5 C API for the result file: datasets created by
// absolute path (intermediate groups made on the way), each with a "unit"
// string attribute, plus scalar / string / small-array attributes.
//
// Errors are sticky: the first failure is kept in status() and every later
// call does nothing, so a caller writes a whole layout and checks once. This
// keeps the layout code (results_h5.cc) a readable list of paths.
//
// Thread safety: Debian's serial libhdf5 is not built thread-safe, so a
// writer holds a process-wide lock from Create() until it is destroyed; any
// other HDF5 use in the process must take HdfLock() too.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hxdem/common/status.h"

namespace hxdem::server {

// The process-wide mutex that serializes HDF5 library calls.
std::mutex& HdfLock();

class H5Writer {
 public:
  // Creates (or truncates) the HDF5 file at `path`.
  static Result<std::unique_ptr<H5Writer>> Create(const std::string& path);

  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;
  ~H5Writer();  // closes the file if Close() was not called; errors are lost

  // Closes the file, flushing it. Returns the first error of the whole write.
  Status Close();
  const Status& status() const { return status_; }

  void Group(const std::string& path);

  // Datasets. `dims` is the shape, slowest-varying first; the data are
  // row-major with product(dims) elements. A zero dimension makes an empty
  // dataset (kept so readers find every path even when a list is empty).
  void Doubles(const std::string& path, const std::vector<hsize_t>& dims, const double* data,
               const std::string& unit);
  void Doubles(const std::string& path, const std::vector<double>& data, const std::string& unit) {
    Doubles(path, {data.size()}, data.data(), unit);
  }
  void Int64s(const std::string& path, const std::vector<hsize_t>& dims, const int64_t* data,
              const std::string& unit);
  void Int64s(const std::string& path, const std::vector<int64_t>& data, const std::string& unit) {
    Int64s(path, {data.size()}, data.data(), unit);
  }
  void Int32s(const std::string& path, const std::vector<hsize_t>& dims, const int32_t* data,
              const std::string& unit);
  void UInt32s(const std::string& path, const std::vector<hsize_t>& dims, const uint32_t* data,
               const std::string& unit);
  // Variable-length UTF-8 strings, 1-D.
  void Strings(const std::string& path, const std::vector<std::string>& data,
               const std::string& unit);

  // Attributes on the group or dataset at `object_path` ("/" is the root).
  void Attr(const std::string& object_path, const std::string& name, double value);
  void Attr(const std::string& object_path, const std::string& name, int64_t value);
  void Attr(const std::string& object_path, const std::string& name, const std::string& value);
  void Attr(const std::string& object_path, const std::string& name, const char* value) {
    Attr(object_path, name, std::string(value));
  }
  void Attr(const std::string& object_path, const std::string& name,
            const std::vector<int32_t>& value);
  void Attr(const std::string& object_path, const std::string& name,
            const std::vector<std::string>& value);

 private:
  H5Writer(std::string path, hid_t file, std::unique_lock<std::mutex> lock);

  // Records the failure of `what` with HDF5's innermost error description.
  void Fail(const std::string& what);
  void Dataset(const std::string& path, hid_t mem_type, hid_t file_type,
               const std::vector<hsize_t>& dims, const void* data, const std::string& unit);
  void WriteAttr(const std::string& object_path, const std::string& name, hid_t mem_type,
                 hid_t file_type, const std::vector<hsize_t>& dims, const void* data);

  std::string path_;
  hid_t file_ = H5I_INVALID_HID;
  hid_t lcpl_ = H5I_INVALID_HID;  // link creation: make intermediate groups
  Status status_;
  std::unique_lock<std::mutex> lock_;
  H5E_auto2_t saved_error_func_ = nullptr;  // HDF5's stderr printer, restored on close
  void* saved_error_data_ = nullptr;
};

}  // namespace hxdem::server
