// An SQLite VFS named "faulty" that forwards to the default one but can be
// told to fail writes with SQLITE_FULL: disk full, injected exactly where
// the test wants it (JobStoreOptions::vfs = "faulty"); it also counts and
// can slow down the syncs.
//
// Header-only for the one test executable that uses it; RegisterFaultyVfs
// is idempotent.
#pragma once

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

namespace hxdem::server::faulty_vfs {

// > 0: that many more writes fail, then writes work again; -1: every write
// fails; 0: none do.
inline std::atomic<int> fail_writes{0};
inline std::atomic<int> failed_writes{0};  // writes refused so far
// Every xSync (fsync) is counted, and takes at least sync_delay_ms: a slow disk.
inline std::atomic<int> syncs{0};
inline std::atomic<int> sync_delay_ms{0};

struct File {
  sqlite3_file base;  // pMethods: our forwarding methods
  // The real file follows this struct in the same allocation.
};

inline sqlite3_file* Real(sqlite3_file* f) { return reinterpret_cast<sqlite3_file*>(reinterpret_cast<File*>(f) + 1); }

inline bool ShouldFail() {
  int n = fail_writes.load();
  while (n != 0) {
    if (n < 0) return ++failed_writes, true;
    if (fail_writes.compare_exchange_weak(n, n - 1)) return ++failed_writes, true;
  }
  return false;
}

inline sqlite3_io_methods& Methods() {
  static sqlite3_io_methods m = {};
  return m;
}

inline int Close(sqlite3_file* f) { return Real(f)->pMethods->xClose(Real(f)); }
inline int Read(sqlite3_file* f, void* b, int n, sqlite3_int64 o) { return Real(f)->pMethods->xRead(Real(f), b, n, o); }
inline int Write(sqlite3_file* f, const void* b, int n, sqlite3_int64 o) {
  if (ShouldFail()) return SQLITE_FULL;
  return Real(f)->pMethods->xWrite(Real(f), b, n, o);
}
inline int Truncate(sqlite3_file* f, sqlite3_int64 s) { return Real(f)->pMethods->xTruncate(Real(f), s); }
inline int Sync(sqlite3_file* f, int flags) {
  ++syncs;
  if (const int ms = sync_delay_ms.load(); ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  return Real(f)->pMethods->xSync(Real(f), flags);
}
inline int FileSize(sqlite3_file* f, sqlite3_int64* s) { return Real(f)->pMethods->xFileSize(Real(f), s); }
inline int Lock(sqlite3_file* f, int l) { return Real(f)->pMethods->xLock(Real(f), l); }
inline int Unlock(sqlite3_file* f, int l) { return Real(f)->pMethods->xUnlock(Real(f), l); }
inline int CheckReservedLock(sqlite3_file* f, int* r) { return Real(f)->pMethods->xCheckReservedLock(Real(f), r); }
inline int FileControl(sqlite3_file* f, int op, void* a) { return Real(f)->pMethods->xFileControl(Real(f), op, a); }
inline int SectorSize(sqlite3_file* f) { return Real(f)->pMethods->xSectorSize(Real(f)); }
inline int DeviceCharacteristics(sqlite3_file* f) { return Real(f)->pMethods->xDeviceCharacteristics(Real(f)); }
inline int ShmMap(sqlite3_file* f, int i, int sz, int ext, void volatile** p) { return Real(f)->pMethods->xShmMap(Real(f), i, sz, ext, p); }
inline int ShmLock(sqlite3_file* f, int off, int n, int flags) { return Real(f)->pMethods->xShmLock(Real(f), off, n, flags); }
inline void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
inline int ShmUnmap(sqlite3_file* f, int del) { return Real(f)->pMethods->xShmUnmap(Real(f), del); }
inline int Fetch(sqlite3_file* f, sqlite3_int64 o, int n, void** p) { return Real(f)->pMethods->xFetch(Real(f), o, n, p); }
inline int Unfetch(sqlite3_file* f, sqlite3_int64 o, void* p) { return Real(f)->pMethods->xUnfetch(Real(f), o, p); }

inline sqlite3_vfs* RealVfs() {
  static sqlite3_vfs* real = sqlite3_vfs_find(nullptr);
  return real;
}

inline int Open(sqlite3_vfs*, const char* name, sqlite3_file* f, int flags, int* out_flags) {
  sqlite3_file* real = Real(f);
  std::memset(real, 0, static_cast<size_t>(RealVfs()->szOsFile));
  const int rc = RealVfs()->xOpen(RealVfs(), name, real, flags, out_flags);
  if (rc != SQLITE_OK || real->pMethods == nullptr) {
    f->pMethods = nullptr;
    return rc;
  }
  sqlite3_io_methods& m = Methods();
  if (m.xClose == nullptr) {
    m.iVersion = real->pMethods->iVersion;
    m.xClose = Close;
    m.xRead = Read;
    m.xWrite = Write;
    m.xTruncate = Truncate;
    m.xSync = Sync;
    m.xFileSize = FileSize;
    m.xLock = Lock;
    m.xUnlock = Unlock;
    m.xCheckReservedLock = CheckReservedLock;
    m.xFileControl = FileControl;
    m.xSectorSize = SectorSize;
    m.xDeviceCharacteristics = DeviceCharacteristics;
    m.xShmMap = ShmMap;
    m.xShmLock = ShmLock;
    m.xShmBarrier = ShmBarrier;
    m.xShmUnmap = ShmUnmap;
    m.xFetch = Fetch;
    m.xUnfetch = Unfetch;
  }
  f->pMethods = &m;
  return SQLITE_OK;
}

// Registers "faulty" (not as the default VFS).
inline void RegisterFaultyVfs() {
  static bool done = [] {
    static sqlite3_vfs vfs = *RealVfs();
    vfs.pNext = nullptr;
    vfs.zName = "faulty";
    vfs.szOsFile = static_cast<int>(sizeof(File)) + RealVfs()->szOsFile;
    vfs.xOpen = Open;
    return sqlite3_vfs_register(&vfs, 0) == SQLITE_OK;
  }();
  (void)done;
}

}  // namespace hxdem::server::faulty_vfs
