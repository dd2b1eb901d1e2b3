#include "server/runner/h5_writer.h"

#include <utility>

namespace hxdem::server {
namespace {

// Closes an HDF5 id when it goes out of scope.
class ScopedId {
 public:
  ScopedId(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ScopedId(const ScopedId&) = delete;
  ScopedId& operator=(const ScopedId&) = delete;
  ~ScopedId() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

herr_t CollectFirstError(unsigned n, const H5E_error2_t* err, void* out) {
  auto* message = static_cast<std::string*>(out);
  if (n == 0 && err != nullptr && err->desc != nullptr) *message = err->desc;
  return 0;
}

// The most specific description on HDF5's error stack (then clears it).
std::string TakeHdfError() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, CollectFirstError, &message);
  H5Eclear2(H5E_DEFAULT);
  return message.empty() ? "unknown HDF5 error" : message;
}

// A variable-length UTF-8 string type; caller closes it.
hid_t NewStringType() {
  const hid_t t = H5Tcopy(H5T_C_S1);
  if (t >= 0) {
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
  }
  return t;
}

hid_t NewSpace(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return H5Screate(H5S_SCALAR);
  return H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
}

}  // namespace

std::mutex& HdfLock() {
  static std::mutex mu;
  return mu;
}

Result<std::unique_ptr<H5Writer>> H5Writer::Create(const std::string& path) {
  std::unique_lock<std::mutex> lock(HdfLock());
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  // Errors come back as Status; HDF5's own stderr dump would only confuse a
  // terminal user or the server log.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) {
    const std::string err = TakeHdfError();
    H5Eset_auto2(H5E_DEFAULT, func, data);
    return Status::Internal("cannot create HDF5 file '" + path + "': " + err +
                            " (does the directory exist and is it writable?)");
  }
  std::unique_ptr<H5Writer> w(new H5Writer(path, file, std::move(lock)));
  w->saved_error_func_ = func;
  w->saved_error_data_ = data;
  return w;
}

H5Writer::H5Writer(std::string path, hid_t file, std::unique_lock<std::mutex> lock)
    : path_(std::move(path)), file_(file), lock_(std::move(lock)) {
  lcpl_ = H5Pcreate(H5P_LINK_CREATE);
  if (lcpl_ < 0 || H5Pset_create_intermediate_group(lcpl_, 1) < 0) {
    Fail("link creation property list");
  }
}

H5Writer::~H5Writer() { (void)Close(); }

Status H5Writer::Close() {
  if (file_ >= 0) {
    if (lcpl_ >= 0) H5Pclose(lcpl_);
    lcpl_ = H5I_INVALID_HID;
    if (H5Fclose(file_) < 0) Fail("closing the file");
    file_ = H5I_INVALID_HID;
    H5Eset_auto2(H5E_DEFAULT, saved_error_func_, saved_error_data_);
    if (lock_.owns_lock()) lock_.unlock();
  }
  return status_;
}

void H5Writer::Fail(const std::string& what) {
  if (!status_.ok()) return;
  status_ = Status::Internal("writing HDF5 file '" + path_ + "' failed at " + what + ": " +
                             TakeHdfError());
}

void H5Writer::Group(const std::string& path) {
  if (!status_.ok() || file_ < 0) return;
  // Idempotent: a group made earlier (explicitly or as an intermediate of a
  // dataset) is fine.
  if (H5Lexists(file_, path.c_str(), H5P_DEFAULT) > 0) return;
  ScopedId g(H5Gcreate2(file_, path.c_str(), lcpl_, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail("group " + path);
}

void H5Writer::Dataset(const std::string& path, hid_t mem_type, hid_t file_type,
                       const std::vector<hsize_t>& dims, const void* data,
                       const std::string& unit) {
  if (!status_.ok() || file_ < 0) return;
  ScopedId space(NewSpace(dims), H5Sclose);
  if (!space.valid()) return Fail("dataspace of " + path);
  ScopedId ds(H5Dcreate2(file_, path.c_str(), file_type, space.get(), lcpl_, H5P_DEFAULT,
                         H5P_DEFAULT),
              H5Dclose);
  if (!ds.valid()) return Fail("dataset " + path);
  hsize_t n = 1;
  for (hsize_t d : dims) n *= d;
  if (n > 0 && H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    return Fail("data of " + path);
  }
  ScopedId str(NewStringType(), H5Tclose);
  const char* unit_c = unit.c_str();
  ScopedId aspace(H5Screate(H5S_SCALAR), H5Sclose);
  ScopedId attr(H5Acreate2(ds.get(), "unit", str.get(), aspace.get(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), str.get(), &unit_c) < 0) {
    return Fail("unit attribute of " + path);
  }
}

void H5Writer::Doubles(const std::string& path, const std::vector<hsize_t>& dims,
                       const double* data, const std::string& unit) {
  Dataset(path, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, dims, data, unit);
}

void H5Writer::Int64s(const std::string& path, const std::vector<hsize_t>& dims,
                      const int64_t* data, const std::string& unit) {
  Dataset(path, H5T_NATIVE_INT64, H5T_STD_I64LE, dims, data, unit);
}

void H5Writer::Int32s(const std::string& path, const std::vector<hsize_t>& dims,
                      const int32_t* data, const std::string& unit) {
  Dataset(path, H5T_NATIVE_INT32, H5T_STD_I32LE, dims, data, unit);
}

void H5Writer::UInt32s(const std::string& path, const std::vector<hsize_t>& dims,
                       const uint32_t* data, const std::string& unit) {
  Dataset(path, H5T_NATIVE_UINT32, H5T_STD_U32LE, dims, data, unit);
}

void H5Writer::Strings(const std::string& path, const std::vector<std::string>& data,
                       const std::string& unit) {
  std::vector<const char*> ptrs;
  ptrs.reserve(data.size());
  for (const std::string& s : data) ptrs.push_back(s.c_str());
  ScopedId str(NewStringType(), H5Tclose);
  Dataset(path, str.get(), str.get(), {data.size()}, ptrs.data(), unit);
}

void H5Writer::WriteAttr(const std::string& object_path, const std::string& name,
                         hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims,
                         const void* data) {
  if (!status_.ok() || file_ < 0) return;
  const std::string what = "attribute '" + name + "' of " + object_path;
  ScopedId obj(H5Oopen(file_, object_path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.valid()) return Fail(what + " (no such object)");
  // Overwriting keeps the writer idempotent for callers that set a value
  // twice (e.g. a default then a specific one).
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  ScopedId space(NewSpace(dims), H5Sclose);
  ScopedId attr(H5Acreate2(obj.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT,
                           H5P_DEFAULT),
                H5Aclose);
  if (!attr.valid() || H5Awrite(attr.get(), mem_type, data) < 0) return Fail(what);
}

void H5Writer::Attr(const std::string& object_path, const std::string& name, double value) {
  WriteAttr(object_path, name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, {}, &value);
}

void H5Writer::Attr(const std::string& object_path, const std::string& name, int64_t value) {
  WriteAttr(object_path, name, H5T_NATIVE_INT64, H5T_STD_I64LE, {}, &value);
}

void H5Writer::Attr(const std::string& object_path, const std::string& name,
                    const std::string& value) {
  // Variable-length: the text lives in the global heap, so long values (the
  // case JSON) do not hit the 64 KiB limit of compact attribute storage.
  ScopedId str(NewStringType(), H5Tclose);
  const char* c = value.c_str();
  WriteAttr(object_path, name, str.get(), str.get(), {}, &c);
}

void H5Writer::Attr(const std::string& object_path, const std::string& name,
                    const std::vector<int32_t>& value) {
  WriteAttr(object_path, name, H5T_NATIVE_INT32, H5T_STD_I32LE, {value.size()}, value.data());
}

void H5Writer::Attr(const std::string& object_path, const std::string& name,
                    const std::vector<std::string>& value) {
  std::vector<const char*> ptrs;
  for (const std::string& s : value) ptrs.push_back(s.c_str());
  ScopedId str(NewStringType(), H5Tclose);
  WriteAttr(object_path, name, str.get(), str.get(), {value.size()}, ptrs.data());
}

}  // namespace hxdem::server
