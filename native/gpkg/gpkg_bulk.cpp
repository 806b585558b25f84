// The Python module optimal_tin.io._gpkg: bulk writing of one GeoPackage feature table and its
// rtree into an SQLite file, for plugin/io/gpkg_write.py.
//
// Kept apart from the geometry core (native/src): this is the only native code that does I/O and
// the only code linked with libsqlite3. gpkg_write.py owns everything else (schema, metadata,
// triggers, the temporary file and its rename or copy); this module only fills tables that
// gpkg_write.py has created: the feature table (fid, geom, fields) and the three shadow tables of
// its rtree, the latter with the same sort-tile-recursive bulk load as rtree_bulk_load() in
// gpkg_write.py (which stays as the reference implementation): full nodes, float32 boxes rounded
// outwards exactly as rtree.c rounds them, node 1 the root, %_rowid in fid order.
//
// Threading: the work runs with the GIL released; once per chunk of rows it re-acquires the GIL
// and calls step(rows), the Python callable that reports progress and raises on cancel. Its
// exception propagates unchanged (the SQLite handles are closed by RAII; the caller deletes the
// temporary file).
#include <fcntl.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <system_error>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

// ---------------------------------------------------------------------------------------------
// SQLite RAII

struct SqliteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Db {
 public:
  explicit Db(const std::string& path) {
    // NOMUTEX: the connection is used by this thread only; no lock per API call.
    int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX,
                             nullptr);
    if (rc != SQLITE_OK) {
      std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close_v2(db_);
      db_ = nullptr;
      throw SqliteError("cannot open " + path + ": " + msg);
    }
    sqlite3_busy_timeout(db_, 30000);
  }
  ~Db() { sqlite3_close_v2(db_); }  // an open transaction is rolled back
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : "unknown error";
      sqlite3_free(err);
      throw SqliteError(msg + " (in: " + sql + ")");
    }
  }
  void check(int rc, const char* what) const {
    if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW)
      throw SqliteError(std::string(what) + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* get() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

class Stmt {
 public:
  Stmt(Db& db, const std::string& sql) : db_(db) {
    db.check(sqlite3_prepare_v3(db.get(), sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &stmt_,
                                nullptr),
             sql.c_str());
  }
  ~Stmt() { sqlite3_finalize(stmt_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  sqlite3_stmt* get() const { return stmt_; }
  // Execute the bound statement once (no result rows expected) and reset it for the next row.
  void run() {
    int rc = sqlite3_step(stmt_);
    if (rc != SQLITE_DONE) {
      sqlite3_reset(stmt_);
      db_.check(rc == SQLITE_ROW ? SQLITE_MISUSE : rc, "insert");
    }
    sqlite3_reset(stmt_);
  }

 private:
  Db& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Progress: step(rows) in Python, with the GIL (it raises CanceledError on cancel).

// Also starts the kernel's writeback of what SQLite has written so far (asynchronously, with
// synchronous=OFF nothing else does before the final fsync), so that the final fsync of the file
// has little left to do.
class Steps {
 public:
  Steps(py::object step, const std::string& path) : step_(std::move(step)) {
    if (!path.empty()) fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  }
  ~Steps() {
    if (fd_ >= 0) ::close(fd_);
  }
  Steps(const Steps&) = delete;
  Steps& operator=(const Steps&) = delete;
  void operator()(std::int64_t rows) const {
#ifdef SYNC_FILE_RANGE_WRITE
    if (fd_ >= 0 && rows > 0) ::sync_file_range(fd_, 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
    if (step_.is_none()) return;
    py::gil_scoped_acquire gil;
    step_(rows);
  }

 private:
  py::object step_;
  int fd_ = -1;
};

// Phase timings on stderr when OPTIMAL_TIN_GPKG_TIMING is set (for profiling only).
class Timer {
 public:
  Timer() : on_(std::getenv("OPTIMAL_TIN_GPKG_TIMING") != nullptr), t_(Clock::now()) {}
  void lap(const char* what) {
    if (!on_) return;
    auto now = Clock::now();
    std::fprintf(stderr, "_gpkg %-24s %8.3f s\n", what, std::chrono::duration<double>(now - t_).count());
    t_ = now;
  }

 private:
  using Clock = std::chrono::steady_clock;
  bool on_;
  Clock::time_point t_;
};

// ---------------------------------------------------------------------------------------------
// Geometry blobs: GeoPackage binary header (+ XYZ envelope for lines/polygons) + ISO WKB, LE.

inline char* put_u32(char* p, std::uint32_t v) {
  std::memcpy(p, &v, 4);  // x86/ARM little endian (checked at module import)
  return p + 4;
}
inline char* put_f64(char* p, double v) {
  std::memcpy(p, &v, 8);
  return p + 8;
}

// rtree.c's rtreeValueDown / rtreeValueUp: the float32 that SQLite stores for a minimum/maximum.
constexpr double kRndTowards = 1.0 - 1.0 / 8388608.0;
constexpr double kRndAway = 1.0 + 1.0 / 8388608.0;
inline float value_down(double d) {
  float f = static_cast<float>(d);
  if (f > d) f = static_cast<float>(d * (d < 0 ? kRndAway : kRndTowards));
  return f;
}
inline float value_up(double d) {
  float f = static_cast<float>(d);
  if (f < d) f = static_cast<float>(d * (d < 0 ? kRndTowards : kRndAway));
  return f;
}

struct Box32 {
  float v[4];  // minx, maxx, miny, maxy
};

// ---------------------------------------------------------------------------------------------
// Fields

constexpr std::size_t kRows = 64;  // rows per INSERT statement

enum FieldKind { kInt64 = 0, kInt32 = 1, kFloat64 = 2, kInt8 = 3 };

struct Field {
  FieldKind kind;
  const void* data;
};

// ---------------------------------------------------------------------------------------------
// R-tree bulk load (sort-tile-recursive), the algorithm of gpkg_write.rtree_bulk_load.

inline void put_be16(unsigned char* p, unsigned v) {
  p[0] = static_cast<unsigned char>(v >> 8);
  p[1] = static_cast<unsigned char>(v & 0xFF);
}
inline void put_be64(unsigned char* p, std::uint64_t v) {
  for (int i = 7; i >= 0; --i, v >>= 8) p[i] = static_cast<unsigned char>(v & 0xFF);
}
inline void put_be_f32(unsigned char* p, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  p[0] = static_cast<unsigned char>(u >> 24);
  p[1] = static_cast<unsigned char>((u >> 16) & 0xFF);
  p[2] = static_cast<unsigned char>((u >> 8) & 0xFF);
  p[3] = static_cast<unsigned char>(u & 0xFF);
}

// STR order of boxes: vertical slices of ~sqrt(P) nodes by x-centre, each slice by y-centre
// (ties broken by position, so the order is deterministic).
std::vector<std::uint32_t> str_order(const std::vector<Box32>& boxes, std::size_t cap) {
  std::size_t n = boxes.size();
  std::size_t nodes = (n + cap - 1) / cap;
  std::size_t per_slice = cap * static_cast<std::size_t>(std::ceil(std::sqrt(double(nodes))));
  struct Key {
    double c;
    std::uint32_t i;
    bool operator<(const Key& o) const { return c < o.c || (c == o.c && i < o.i); }
  };
  std::vector<Key> keys(n);  // sorted in place: no indirection, cache-friendly
  for (std::size_t i = 0; i < n; ++i)
    keys[i] = {double(boxes[i].v[0]) + double(boxes[i].v[1]), static_cast<std::uint32_t>(i)};
  std::sort(keys.begin(), keys.end());
  for (std::size_t r = 0; r < n; ++r) {
    const Box32& b = boxes[keys[r].i];
    keys[r].c = double(b.v[2]) + double(b.v[3]);
  }
  for (std::size_t lo = 0; lo < n; lo += per_slice)
    std::sort(keys.begin() + lo, keys.begin() + std::min(n, lo + per_slice));
  std::vector<std::uint32_t> order(n);
  for (std::size_t r = 0; r < n; ++r) order[r] = keys[r].i;
  return order;
}

void rtree_bulk_load(Db& db, const std::string& rtree_q_node, const std::string& rtree_q_parent,
                     const std::string& rtree_q_rowid, std::vector<Box32> boxes,
                     std::int64_t chunk, const Steps& step) {
  std::size_t node_size = 0;
  {
    Stmt q(db, "SELECT length(data) FROM " + rtree_q_node + " WHERE nodeno = 1");
    if (sqlite3_step(q.get()) != SQLITE_ROW) throw SqliteError("the rtree has no root node");
    node_size = static_cast<std::size_t>(sqlite3_column_int64(q.get(), 0));
  }
  std::size_t cap = (node_size - 4) / 24;
  if (node_size < 4 + 2 * 24) throw SqliteError("unexpected rtree node size");
  std::size_t m = boxes.size();
  Stmt put_node(db, "INSERT OR REPLACE INTO " + rtree_q_node + " VALUES (?, ?)");
  Stmt put_parent(db, "INSERT INTO " + rtree_q_parent + " VALUES (?, ?)");
  Stmt put_rowid(db, "INSERT INTO " + rtree_q_rowid + " VALUES (?, ?)");
  std::vector<unsigned char> buf(node_size);

  // Pack entries[lo, hi) (ids with boxes) into node `no`.
  auto write_node = [&](std::int64_t no, const std::int64_t* ids, const Box32* b, std::size_t count,
                        int depth) {
    std::fill(buf.begin(), buf.end(), 0);
    if (depth >= 0) put_be16(buf.data(), static_cast<unsigned>(depth));
    put_be16(buf.data() + 2, static_cast<unsigned>(count));
    unsigned char* p = buf.data() + 4;
    for (std::size_t i = 0; i < count; ++i, p += 24) {
      put_be64(p, static_cast<std::uint64_t>(ids[i]));
      for (int k = 0; k < 4; ++k) put_be_f32(p + 8 + 4 * k, b[i].v[k]);
    }
    sqlite3_bind_int64(put_node.get(), 1, no);
    sqlite3_bind_blob(put_node.get(), 2, buf.data(), static_cast<int>(node_size), SQLITE_STATIC);
    put_node.run();
  };

  Timer timer;
  std::vector<std::int64_t> entries(m);
  std::iota(entries.begin(), entries.end(), std::int64_t(1));
  std::vector<std::int64_t> leaf_of_fid(m, 1);
  std::int64_t next_no = 2;
  int depth = 0;
  std::vector<std::int64_t> e2;
  std::vector<Box32> b2;
  while (entries.size() > cap) {
    step(0);
    std::vector<std::uint32_t> order = str_order(boxes, cap);
    timer.lap("rtree: STR order");
    step(0);
    std::size_t n = entries.size();
    e2.resize(n);
    b2.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      e2[i] = entries[order[i]];
      b2[i] = boxes[order[i]];
    }
    order.clear();
    order.shrink_to_fit();
    std::size_t count = (n + cap - 1) / cap;
    std::vector<std::int64_t> numbers(count);
    std::vector<Box32> parent_boxes(count);
    for (std::size_t j = 0; j < count; ++j) {
      std::int64_t no = next_no + static_cast<std::int64_t>(j);
      numbers[j] = no;
      std::size_t lo = j * cap, hi = std::min(n, lo + cap);
      Box32 u = b2[lo];
      for (std::size_t i = lo; i < hi; ++i) {
        const Box32& b = b2[i];
        u.v[0] = std::min(u.v[0], b.v[0]);
        u.v[1] = std::max(u.v[1], b.v[1]);
        u.v[2] = std::min(u.v[2], b.v[2]);
        u.v[3] = std::max(u.v[3], b.v[3]);
        if (depth == 0) {
          leaf_of_fid[static_cast<std::size_t>(e2[i] - 1)] = no;
        } else {
          sqlite3_bind_int64(put_parent.get(), 1, e2[i]);
          sqlite3_bind_int64(put_parent.get(), 2, no);
          put_parent.run();
        }
      }
      parent_boxes[j] = u;
      write_node(no, e2.data() + lo, b2.data() + lo, hi - lo, -1);
    }
    timer.lap("rtree: nodes of a level");
    next_no += static_cast<std::int64_t>(count);
    entries = std::move(numbers);
    boxes = std::move(parent_boxes);
    ++depth;
  }
  if (depth) {
    for (std::int64_t child : entries) {
      sqlite3_bind_int64(put_parent.get(), 1, child);
      sqlite3_bind_int64(put_parent.get(), 2, 1);
      put_parent.run();
    }
  }
  write_node(1, entries.data(), boxes.data(), entries.size(), depth);
  timer.lap("rtree: root");
  // %_rowid in fid order: appending to its b-tree is the cheap case.
  // (kRows rows per statement, as for the features: the per-statement cost dominates here)
  std::string many = "INSERT INTO " + rtree_q_rowid + " VALUES (?, ?)";
  for (std::size_t r = 1; r < kRows; ++r) many += ", (?, ?)";
  Stmt put_rowids(db, many);
  const std::size_t full = m / kRows * kRows;  // rows going kRows at a time
  for (std::size_t lo = 0; lo < m; lo += static_cast<std::size_t>(chunk)) {
    std::size_t hi = std::min(m, lo + static_cast<std::size_t>(chunk));
    for (std::size_t i = lo; i < hi; ++i) {
      if (i < full) {
        int base = static_cast<int>(2 * (i % kRows));
        sqlite3_bind_int64(put_rowids.get(), base + 1, static_cast<std::int64_t>(i + 1));
        sqlite3_bind_int64(put_rowids.get(), base + 2, leaf_of_fid[i]);
        if (i % kRows == kRows - 1) put_rowids.run();
      } else {
        sqlite3_bind_int64(put_rowid.get(), 1, static_cast<std::int64_t>(i + 1));
        sqlite3_bind_int64(put_rowid.get(), 2, leaf_of_fid[i]);
        put_rowid.run();
      }
    }
    step(static_cast<std::int64_t>(hi - lo));
  }
  timer.lap("rtree: %_rowid");
}

// ---------------------------------------------------------------------------------------------
// One feature table

using Xyz = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Conn = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

py::object write_table(const std::string& path, const std::string& table,
                       const std::string& rtree, int wkb_type, std::int32_t srs_id, Xyz xyz,
                       Conn conn, py::list fields, std::int64_t chunk, py::object step_fn) {
  if (xyz.ndim() != 2 || xyz.shape(1) != 3) throw py::value_error("xyz must have shape (n, 3)");
  std::size_t k;  // points per feature in the WKB
  std::size_t width;  // connectivity columns
  switch (wkb_type) {
    case 1001: k = 1; width = 1; break;
    case 1002: k = 2; width = 2; break;
    case 1003: k = 4; width = 3; break;
    default: throw py::value_error("wkb_type must be 1001, 1002 or 1003");
  }
  if (!(width == 1 ? conn.ndim() == 1 : conn.ndim() == 2 && conn.shape(1) == (py::ssize_t)width))
    throw py::value_error("connectivity has the wrong shape for this geometry");
  if (chunk <= 0) throw py::value_error("chunk must be positive");
  const std::size_t m = static_cast<std::size_t>(conn.shape(0));
  const std::size_t n = static_cast<std::size_t>(xyz.shape(0));
  const std::int64_t* c = conn.data();
  for (std::size_t i = 0; i < m * width; ++i)
    if (c[i] < 0 || static_cast<std::size_t>(c[i]) >= n)
      throw py::value_error("connectivity refers to vertices outside the xyz array");

  std::vector<Field> cols;
  std::vector<py::array> keep;  // the field buffers stay alive (and unchanged) while we write
  for (py::handle item : fields) {
    auto pair = item.cast<py::tuple>();
    int kind = pair[0].cast<int>();
    py::array a = pair[1].cast<py::array>();
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != m ||
        !(a.flags() & py::array::c_style))
      throw py::value_error("fields must be contiguous 1-d arrays of one value per feature");
    char want = kind == kFloat64 ? 'f' : 'i';
    std::size_t size = kind == kInt64 || kind == kFloat64 ? 8 : kind == kInt32 ? 4 : 1;
    if (kind < 0 || kind > 3 || a.dtype().kind() != want ||
        static_cast<std::size_t>(a.itemsize()) != size)
      throw py::value_error("field array dtype does not match its kind");
    cols.push_back({static_cast<FieldKind>(kind), a.data()});
    keep.push_back(a);
  }
  const double* p = xyz.data();
  static const int ring[4] = {0, 1, 2, 0};
  const std::size_t env = k > 1 ? 48 : 0;
  const std::size_t head = wkb_type == 1003 ? 13 : wkb_type == 1002 ? 9 : 5;
  const std::size_t blob_size = 8 + env + head + 24 * k;
  Steps step(step_fn, path);

  double ext[4] = {INFINITY, INFINITY, -INFINITY, -INFINITY};  // minx, miny, maxx, maxy
  {
    py::gil_scoped_release release;
    Timer timer;
    Db db(path);
    db.exec("PRAGMA journal_mode = OFF; PRAGMA synchronous = OFF; PRAGMA cache_size = -65536; "
            "PRAGMA temp_store = MEMORY; PRAGMA locking_mode = EXCLUSIVE; BEGIN IMMEDIATE");
    // Rows go in kRows at a time through one multi-row INSERT (plus a one-row statement for the
    // rest): each execution of an INSERT into an AUTOINCREMENT table also reads and rewrites its
    // sqlite_sequence row, which would otherwise cost as much as the row itself.
    const std::size_t ncol = cols.size() + 2;  // values per row
    std::string row = "(?";
    for (std::size_t f = 1; f < ncol; ++f) row += ", ?";
    row += ")";
    std::string many = "INSERT INTO " + table + " VALUES " + row;
    for (std::size_t r = 1; r < kRows; ++r) many += ", " + row;
    std::vector<Box32> boxes(m);
    {
      Stmt ins_many(db, many);
      Stmt ins_one(db, "INSERT INTO " + table + " VALUES " + row);
      // kRows blob buffers: a statement reads its bound blobs (SQLITE_STATIC) when it runs.
      std::vector<char> blobs(blob_size * kRows);
      char* q = blobs.data();
      q[0] = 'G';
      q[1] = 'P';
      q[2] = 0;
      q[3] = k > 1 ? 0x05 : 0x01;  // little endian; envelope XYZ (lines/polygons) or none
      std::memcpy(q + 4, &srs_id, 4);
      q = blobs.data() + 8 + env;
      q[0] = 1;
      q = put_u32(q + 1, static_cast<std::uint32_t>(wkb_type));
      if (wkb_type == 1003) q = put_u32(put_u32(q, 1), 4);
      else if (wkb_type == 1002) q = put_u32(q, 2);
      const std::size_t pts_offset = static_cast<std::size_t>(q - blobs.data());
      for (std::size_t r = 1; r < kRows; ++r)
        std::memcpy(blobs.data() + r * blob_size, blobs.data(), blob_size);
      std::size_t pending = 0;  // rows bound to ins_many and not yet run
      for (std::size_t lo = 0; lo < m; lo += static_cast<std::size_t>(chunk)) {
        std::size_t hi = std::min(m, lo + static_cast<std::size_t>(chunk));
        for (std::size_t i = lo; i < hi; ++i) {
          // Rows of the last, incomplete group of kRows go one by one.
          bool single = (i / kRows + 1) * kRows > m;
          sqlite3_stmt* s = single ? ins_one.get() : ins_many.get();
          char* blob = blobs.data() + (single ? 0 : pending) * blob_size;
          char* pts = blob + pts_offset;
          int base = single ? 0 : static_cast<int>(pending * ncol);
          const std::int64_t* ci = c + i * width;
          double lo3[3], hi3[3];
          const double* v0 = p + 3 * ci[0];
          for (int d = 0; d < 3; ++d) lo3[d] = hi3[d] = v0[d];
          char* w = pts;
          for (std::size_t j = 0; j < k; ++j) {
            const double* v = p + 3 * ci[k == 4 ? ring[j] : j];
            for (int d = 0; d < 3; ++d) {
              w = put_f64(w, v[d]);
              lo3[d] = std::min(lo3[d], v[d]);
              hi3[d] = std::max(hi3[d], v[d]);
            }
          }
          if (env) {
            char* e = blob + 8;
            e = put_f64(e, lo3[0]);
            e = put_f64(e, hi3[0]);
            e = put_f64(e, lo3[1]);
            e = put_f64(e, hi3[1]);
            e = put_f64(e, lo3[2]);
            put_f64(e, hi3[2]);
          }
          ext[0] = std::min(ext[0], lo3[0]);
          ext[1] = std::min(ext[1], lo3[1]);
          ext[2] = std::max(ext[2], hi3[0]);
          ext[3] = std::max(ext[3], hi3[1]);
          boxes[i] = {{value_down(lo3[0]), value_up(hi3[0]), value_down(lo3[1]), value_up(hi3[1])}};

          sqlite3_bind_int64(s, base + 1, static_cast<std::int64_t>(i + 1));
          sqlite3_bind_blob(s, base + 2, blob, static_cast<int>(blob_size), SQLITE_STATIC);
          for (std::size_t f = 0; f < cols.size(); ++f) {
            int slot = base + static_cast<int>(f) + 3;
            switch (cols[f].kind) {
              case kInt64:
                sqlite3_bind_int64(s, slot, static_cast<const std::int64_t*>(cols[f].data)[i]);
                break;
              case kInt32:
                sqlite3_bind_int(s, slot, static_cast<const std::int32_t*>(cols[f].data)[i]);
                break;
              case kInt8:
                sqlite3_bind_int(s, slot, static_cast<const std::int8_t*>(cols[f].data)[i]);
                break;
              case kFloat64: {
                double v = static_cast<const double*>(cols[f].data)[i];
                if (std::isnan(v)) sqlite3_bind_null(s, slot);  // as SQLite stores a NaN
                else sqlite3_bind_double(s, slot, v);
                break;
              }
            }
          }
          if (single) {
            ins_one.run();
          } else if (++pending == kRows) {
            ins_many.run();
            pending = 0;
          }
        }
        step(static_cast<std::int64_t>(hi - lo));
      }
    }
    timer.lap("rows");
    if (m) {
      auto quote = [](const std::string& name) {
        std::string out = "\"";
        for (char ch : name) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        return out + "\"";
      };
      rtree_bulk_load(db, quote(rtree + "_node"), quote(rtree + "_parent"),
                      quote(rtree + "_rowid"), std::move(boxes), chunk, step);
    }
    db.exec("COMMIT");
    timer.lap("commit");
  }
  if (!m) return py::none();
  return py::make_tuple(ext[0], ext[1], ext[2], ext[3]);
}

// fsync(path) in pieces so that progress can be reported: sync_file_range over `piece` bytes at a
// time (step(1) after each), then fsync for the metadata. Returns the number of pieces.
std::int64_t sync_file(const std::string& path, std::int64_t piece, py::object step_fn) {
  Steps step(step_fn, "");
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "open " + path);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  off_t size = ::lseek(fd, 0, SEEK_END);
  std::int64_t pieces = 0;
  {
    py::gil_scoped_release release;
#ifdef SYNC_FILE_RANGE_WRITE
    for (off_t off = 0; off < size; off += piece) {
      ::sync_file_range(fd, off, piece,
                        SYNC_FILE_RANGE_WAIT_BEFORE | SYNC_FILE_RANGE_WRITE |
                            SYNC_FILE_RANGE_WAIT_AFTER);
      ++pieces;
      step(1);
    }
#endif
    if (::fsync(fd) != 0) throw std::system_error(errno, std::generic_category(), "fsync " + path);
  }
  return pieces;
}

}  // namespace

PYBIND11_MODULE(_gpkg, m) {
  m.doc() = "Bulk GeoPackage table + rtree writer for optimal_tin.io.gpkg_write (use that module).";
  {
    const std::uint16_t one = 1;
    unsigned char first;
    std::memcpy(&first, &one, 1);
    if (first != 1) throw std::runtime_error("_gpkg needs a little-endian machine");
  }
  static py::exception<SqliteError> sqlite_error(m, "SqliteError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const SqliteError& e) {
      sqlite_error(e.what());
    }
  });
  m.attr("sqlite_version") = sqlite3_libversion();
  m.attr("INT64") = static_cast<int>(kInt64);
  m.attr("INT32") = static_cast<int>(kInt32);
  m.attr("FLOAT64") = static_cast<int>(kFloat64);
  m.attr("INT8") = static_cast<int>(kInt8);
  m.def("write_table", &write_table, py::arg("path"), py::arg("table"), py::arg("rtree"),
        py::arg("wkb_type"), py::arg("srs_id"), py::arg("xyz"), py::arg("connectivity"),
        py::arg("fields"), py::arg("chunk"), py::arg("step") = py::none(),
        "Fill the empty feature table `table` (an SQL-quoted name) of the SQLite file at path with "
        "fid 1..m, GeoPackage geometry blobs and the fields [(kind, array)], then bulk-load the "
        "empty rtree `rtree` (bare name) with their boxes; one transaction, no journal. Returns "
        "the extent (minx, miny, maxx, maxy) or None for no rows. step(rows) is called (with the "
        "GIL) after every `chunk` rows and between rtree levels; its exceptions propagate.");
  m.def("sync_file", &sync_file, py::arg("path"), py::arg("piece"), py::arg("step") = py::none(),
        "fsync the file at path, `piece` bytes at a time, calling step(1) after each piece.");
}
