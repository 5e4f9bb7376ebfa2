#include "lincov_mc/montecarlo/sample_store.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <stdexcept>
#include <system_error>

namespace lincov_mc::montecarlo {

namespace {

using Json = nlohmann::ordered_json;

[[noreturn]] void hdf5_fail(const std::string& what) { throw std::runtime_error("HDF5: " + what); }

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) hdf5_fail(what);
  return id;
}

void check_status(herr_t status, const std::string& what) {
  if (status < 0) hdf5_fail(what);
}

/// Closes an HDF5 handle with the function it belongs to.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  Handle(Handle&& o) noexcept : id_(o.id_), closer_(o.closer_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    closer_ = o.closer_;
    o.id_ = -1;
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }
  hid_t get() const { return id_; }
  void reset() {
    if (id_ >= 0 && closer_ != nullptr) closer_(id_);
    id_ = -1;
  }

 private:
  hid_t id_ = -1;
  herr_t (*closer_)(hid_t) = nullptr;
};

/// One per-sample dataset: its path, the shape of one row, and how a record fills a row.
struct Field {
  std::string path;
  std::vector<hsize_t> inner;  ///< the row's shape (rank − 1 dimensions)
  bool grid = false;           ///< only in a full store
  std::function<void(const SampleRecord&, double*)> get;
  std::function<void(SampleRecord&, const double*)> set;
  hsize_t row_size() const {
    hsize_t n = 1;
    for (hsize_t d : inner) n *= d;
    return n;
  }
};

using VecMember = Eigen::VectorXd KeyTimeSample::*;
using DvMember = Eigen::VectorXd ManeuverSample::*;
using GridMember = Eigen::VectorXd GridSample::*;

void copy_out(const Eigen::VectorXd& v, Eigen::Index size, double* out, const char* what) {
  if (v.size() != size) {
    throw std::invalid_argument(std::string("sample store: ") + what + " of size " +
                                std::to_string(v.size()) + ", expected " + std::to_string(size));
  }
  for (Eigen::Index i = 0; i < size; ++i) out[i] = v(i);
}

std::vector<Field> fields(const StoreLayout& L) {
  std::vector<Field> f;
  const auto n = static_cast<hsize_t>(L.n);
  const auto nn = static_cast<hsize_t>(L.n_nav);
  const auto nr = static_cast<hsize_t>(L.n_report);
  const auto ndv = static_cast<hsize_t>(L.n_dv);
  const auto K = static_cast<hsize_t>(L.key_times);
  const auto M = static_cast<hsize_t>(L.maneuvers);
  const auto G = static_cast<hsize_t>(L.grid_points);
  f.push_back({"dx0",
               {n},
               false,
               [n](const SampleRecord& r, double* o) {
                 copy_out(r.dx0, static_cast<Eigen::Index>(n), o, "dx0");
               },
               [n](SampleRecord& r, const double* i) {
                 r.dx0 = Eigen::Map<const Eigen::VectorXd>(i, static_cast<Eigen::Index>(n));
               }});
  f.push_back({"de0",
               {nn},
               false,
               [nn](const SampleRecord& r, double* o) {
                 copy_out(r.de0, static_cast<Eigen::Index>(nn), o, "de0");
               },
               [nn](SampleRecord& r, const double* i) {
                 r.de0 = Eigen::Map<const Eigen::VectorXd>(i, static_cast<Eigen::Index>(nn));
               }});
  const std::vector<std::tuple<const char*, VecMember, hsize_t>> key = {
      {"key/dx", &KeyTimeSample::dx, n},
      {"key/dx_hat", &KeyTimeSample::dx_hat, nn},
      {"key/de", &KeyTimeSample::de, nn},
      {"key/report_dx", &KeyTimeSample::report_dx, nr},
      {"key/report_dx_hat", &KeyTimeSample::report_dx_hat, nr},
      {"key/report_de", &KeyTimeSample::report_de, nr}};
  for (const auto& [path, member, d] : key) {
    f.push_back({path,
                 {K, d},
                 false,
                 [K, d, member = member, path = path](const SampleRecord& r, double* o) {
                   if (r.key_times.size() != K) {
                     throw std::invalid_argument("sample store: a record with " +
                                                 std::to_string(r.key_times.size()) +
                                                 " key times, expected " + std::to_string(K));
                   }
                   for (hsize_t k = 0; k < K; ++k) {
                     copy_out(r.key_times[k].*member, static_cast<Eigen::Index>(d), o + k * d,
                              path);
                   }
                 },
                 [K, d, member = member](SampleRecord& r, const double* i) {
                   r.key_times.resize(K);
                   for (hsize_t k = 0; k < K; ++k) {
                     r.key_times[k].*member =
                         Eigen::Map<const Eigen::VectorXd>(i + k * d, static_cast<Eigen::Index>(d));
                   }
                 }});
  }
  const std::vector<std::tuple<const char*, DvMember>> dv = {
      {"maneuver/dv_commanded", &ManeuverSample::dv_commanded},
      {"maneuver/dv_applied", &ManeuverSample::dv_applied}};
  for (const auto& [path, member] : dv) {
    f.push_back(
        {path,
         {M, ndv},
         false,
         [M, ndv, member = member, path = path](const SampleRecord& r, double* o) {
           if (r.maneuvers.size() != M) {
             throw std::invalid_argument(
                 "sample store: a record with another number "
                 "of maneuvers");
           }
           for (hsize_t k = 0; k < M; ++k) {
             copy_out(r.maneuvers[k].*member, static_cast<Eigen::Index>(ndv), o + k * ndv, path);
           }
         },
         [M, ndv, member = member](SampleRecord& r, const double* i) {
           r.maneuvers.resize(M);
           for (hsize_t k = 0; k < M; ++k) {
             r.maneuvers[k].*member =
                 Eigen::Map<const Eigen::VectorXd>(i + k * ndv, static_cast<Eigen::Index>(ndv));
           }
         }});
  }
  const auto C = static_cast<hsize_t>(L.counters);
  f.push_back({"counters",
               {C},
               false,
               [C](const SampleRecord& r, double* o) {
                 copy_out(r.counters, static_cast<Eigen::Index>(C), o, "counters");
               },
               [C](SampleRecord& r, const double* i) {
                 r.counters = Eigen::Map<const Eigen::VectorXd>(i, static_cast<Eigen::Index>(C));
               }});
  if (L.level == StoreLevel::kFull) {
    const std::vector<std::tuple<const char*, GridMember>> grid = {
        {"grid/report_dx", &GridSample::report_dx},
        {"grid/report_dx_hat", &GridSample::report_dx_hat},
        {"grid/report_de", &GridSample::report_de}};
    for (const auto& [path, member] : grid) {
      f.push_back({path,
                   {G, nr},
                   true,
                   [G, nr, member = member, path = path](const SampleRecord& r, double* o) {
                     if (r.grid.size() != G) {
                       throw std::invalid_argument("sample store: a record with " +
                                                   std::to_string(r.grid.size()) +
                                                   " grid points, expected " + std::to_string(G));
                     }
                     for (hsize_t k = 0; k < G; ++k) {
                       copy_out(r.grid[k].*member, static_cast<Eigen::Index>(nr), o + k * nr, path);
                     }
                   },
                   [G, nr, member = member](SampleRecord& r, const double* i) {
                     r.grid.resize(G);
                     for (hsize_t k = 0; k < G; ++k) {
                       r.grid[k].*member = Eigen::Map<const Eigen::VectorXd>(
                           i + k * nr, static_cast<Eigen::Index>(nr));
                     }
                   }});
    }
  }
  return f;
}

Handle no_times_plist(hid_t cls) {
  Handle p(check(H5Pcreate(cls), "property list"), H5Pclose);
  check_status(H5Pset_obj_track_times(p.get(), 0), "track times");
  return p;
}

void write_string_attribute(hid_t obj, const char* name, const std::string& value) {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), "string size");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string charset");
  Handle space(check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle attr(check(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    std::string("attribute ") + name),
              H5Aclose);
  const char* data = value.c_str();
  check_status(H5Awrite(attr.get(), type.get(), &data), std::string("attribute ") + name);
}

std::string read_string_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) hdf5_fail(std::string("missing attribute ") + name);
  Handle attr(check(H5Aopen(obj, name, H5P_DEFAULT), std::string("attribute ") + name), H5Aclose);
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), "string size");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string charset");
  char* data = nullptr;
  check_status(H5Aread(attr.get(), type.get(), &data), std::string("attribute ") + name);
  std::string out = data != nullptr ? data : "";
  H5free_memory(data);
  return out;
}

template <typename T>
void write_scalar_attribute(hid_t obj, const char* name, hid_t type, T value) {
  Handle space(check(H5Screate(H5S_SCALAR), "scalar space"), H5Sclose);
  Handle attr(check(H5Acreate2(obj, name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    std::string("attribute ") + name),
              H5Aclose);
  check_status(H5Awrite(attr.get(), type, &value), std::string("attribute ") + name);
}

template <typename T>
T read_scalar_attribute(hid_t obj, const char* name, hid_t type) {
  if (H5Aexists(obj, name) <= 0) hdf5_fail(std::string("missing attribute ") + name);
  Handle attr(check(H5Aopen(obj, name, H5P_DEFAULT), std::string("attribute ") + name), H5Aclose);
  T value{};
  check_status(H5Aread(attr.get(), type, &value), std::string("attribute ") + name);
  return value;
}

/// A dataset of rows, created with the row shape `inner` and the first dimension unlimited.
Handle create_rows(hid_t file, const std::string& path, const std::vector<hsize_t>& inner,
                   hid_t type, hsize_t chunk_rows, bool compress) {
  std::vector<hsize_t> dims{0};
  std::vector<hsize_t> maxdims{H5S_UNLIMITED};
  std::vector<hsize_t> chunk{chunk_rows};
  for (hsize_t d : inner) {
    dims.push_back(d);
    maxdims.push_back(d == 0 ? H5S_UNLIMITED : d);  // a chunk dimension may not exceed it
    chunk.push_back(std::max<hsize_t>(d, 1));
  }
  Handle space(check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
                     "dataspace of " + path),
               H5Sclose);
  Handle dcpl = no_times_plist(H5P_DATASET_CREATE);
  check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
               "chunk of " + path);
  if (compress) {
    check_status(H5Pset_shuffle(dcpl.get()), "shuffle of " + path);
    check_status(H5Pset_deflate(dcpl.get(), 4), "deflate of " + path);
  }
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), "link plist"), H5Pclose);
  check_status(H5Pset_create_intermediate_group(lcpl.get(), 1), "intermediate groups");
  return Handle(
      check(H5Dcreate2(file, path.c_str(), type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
            "create " + path),
      H5Dclose);
}

/// Appends `rows` rows of `row_size` values to a dataset of rows.
void append_rows(hid_t dset, hid_t mem_type, const void* data, hsize_t rows,
                 const std::vector<hsize_t>& inner, const std::string& path) {
  if (rows == 0) return;
  Handle fspace0(check(H5Dget_space(dset), "space of " + path), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(fspace0.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(fspace0.get(), dims.data(), nullptr);
  const hsize_t old_rows = dims[0];
  dims[0] = old_rows + rows;
  check_status(H5Dset_extent(dset, dims.data()), "extend " + path);
  Handle fspace(check(H5Dget_space(dset), "space of " + path), H5Sclose);
  std::vector<hsize_t> start(dims.size(), 0);
  std::vector<hsize_t> count{rows};
  for (hsize_t d : inner) count.push_back(d);
  start[0] = old_rows;
  check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   count.data(), nullptr),
               "select " + path);
  Handle mspace(check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                      "memory space"),
                H5Sclose);
  check_status(H5Dwrite(dset, mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data),
               "write " + path);
}

void read_rows(hid_t file, const std::string& path, hid_t mem_type, void* data, hsize_t first,
               hsize_t rows, const std::vector<hsize_t>& inner) {
  if (rows == 0) return;
  Handle dset(check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle fspace(check(H5Dget_space(dset.get()), "space of " + path), H5Sclose);
  std::vector<hsize_t> start(inner.size() + 1, 0);
  std::vector<hsize_t> count{rows};
  for (hsize_t d : inner) count.push_back(d);
  start[0] = first;
  check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start.data(), nullptr,
                                   count.data(), nullptr),
               "select " + path);
  Handle mspace(check(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                      "memory space"),
                H5Sclose);
  check_status(H5Dread(dset.get(), mem_type, mspace.get(), fspace.get(), H5P_DEFAULT, data),
               "read " + path);
}

hsize_t dataset_rows(hid_t file, const std::string& path) {
  Handle dset(check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle space(check(H5Dget_space(dset.get()), "space of " + path), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(rank, 1)));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims[0];
}

Handle vlen_string_type() {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), "string size");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "string charset");
  return type;
}

struct SilenceHdf5 {
  SilenceHdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

}  // namespace

std::string to_string(StoreLevel level) {
  switch (level) {
    case StoreLevel::kNone:
      return "none";
    case StoreLevel::kKeyTimes:
      return "keytimes";
    case StoreLevel::kFull:
      return "full";
  }
  return "none";
}

std::optional<StoreLevel> parse_store_level(const std::string& text) {
  if (text == "none") return StoreLevel::kNone;
  if (text == "keytimes") return StoreLevel::kKeyTimes;
  if (text == "full") return StoreLevel::kFull;
  return std::nullopt;
}

bool StoreLayout::compatible(const StoreLayout& o) const {
  return level == o.level && system == o.system && seed == o.seed && n == o.n && n_nav == o.n_nav &&
         n_report == o.n_report && n_dv == o.n_dv && key_times == o.key_times &&
         maneuvers == o.maneuvers && grid_points == o.grid_points && counters == o.counters &&
         description == o.description;
}

StoreLayout store_layout(const MonteCarloRun& run, StoreLevel level) {
  StoreLayout L;
  L.level = level;
  L.system = run.system;
  L.seed = run.seed;
  L.first_sample = run.first_sample;
  L.end_sample = run.end_sample;
  L.n = run.initial_dispersion_covariance.rows();
  L.n_nav = run.initial_knowledge_covariance.rows();
  L.n_report = run.report_blocks.empty()
                   ? 0
                   : run.report_blocks.back().error_offset + run.report_blocks.back().error_size;
  L.n_dv = static_cast<Eigen::Index>(run.dv_labels.size());
  L.key_times = run.reference.key_names.size();
  L.maneuvers = run.reference.maneuver_names.size();
  L.grid_points = run.reference.grid_t_s.size();
  L.counters = run.counter_names.size();
  auto blocks = [](const std::vector<BlockInfo>& bs) {
    Json a = Json::array();
    for (const BlockInfo& b : bs) {
      a.push_back(
          {{"name", b.name}, {"error_offset", b.error_offset}, {"error_size", b.error_size}});
    }
    return a;
  };
  L.description = {{"truth_blocks", blocks(run.truth_blocks)},
                   {"nav_blocks", blocks(run.nav_blocks)},
                   {"report_blocks", blocks(run.report_blocks)},
                   {"dv_labels", run.dv_labels},
                   {"counter_names", run.counter_names},
                   {"key_names", run.reference.key_names},
                   {"key_t_s", run.reference.key_t_s},
                   {"maneuver_names", run.reference.maneuver_names},
                   {"maneuver_t_s", run.reference.maneuver_t_s},
                   {"grid_t_s", run.reference.grid_t_s}};
  L.provenance = core::to_json(run.provenance).dump();
  return L;
}

// --- Writer -------------------------------------------------------------------------------------

struct StoreWriter::Impl {
  StoreLayout layout;
  std::vector<Field> fields;
  Handle file;
  std::vector<Handle> datasets;  ///< per field
  Handle index, stream_key;
  std::vector<SampleRecord> pending;
  std::vector<SampleFailure> failures;
  bool closed = false;

  void flush() {
    if (pending.empty()) return;
    const hsize_t rows = pending.size();
    std::vector<std::int64_t> idx(rows);
    std::vector<std::uint64_t> keys(2 * rows);
    for (hsize_t r = 0; r < rows; ++r) {
      idx[r] = pending[r].index;
      keys[2 * r] = layout.seed;
      keys[2 * r + 1] = static_cast<std::uint64_t>(pending[r].index);
    }
    append_rows(index.get(), H5T_NATIVE_INT64, idx.data(), rows, {}, "index");
    append_rows(stream_key.get(), H5T_NATIVE_UINT64, keys.data(), rows, {2}, "stream_key");
    std::vector<double> buffer;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const hsize_t size = fields[f].row_size();
      buffer.assign(rows * size, 0.0);
      for (hsize_t r = 0; r < rows; ++r) fields[f].get(pending[r], buffer.data() + r * size);
      append_rows(datasets[f].get(), H5T_NATIVE_DOUBLE, buffer.data(), rows, fields[f].inner,
                  fields[f].path);
    }
    pending.clear();
  }

  void finish() {
    if (closed) return;
    flush();
    const hsize_t nf = failures.size();
    Handle fi = create_rows(file.get(), "failures/index", {}, H5T_STD_I64LE, 64, false);
    Handle ft = create_rows(file.get(), "failures/t_s", {}, H5T_IEEE_F64LE, 64, false);
    Handle string_type = vlen_string_type();
    Handle fr = create_rows(file.get(), "failures/reason", {}, string_type.get(), 64, false);
    std::vector<std::int64_t> idx;
    std::vector<double> t;
    std::vector<const char*> reasons;
    for (const SampleFailure& f : failures) {
      idx.push_back(f.index);
      t.push_back(f.t_s);
      reasons.push_back(f.reason.c_str());
    }
    append_rows(fi.get(), H5T_NATIVE_INT64, idx.data(), nf, {}, "failures/index");
    append_rows(ft.get(), H5T_NATIVE_DOUBLE, t.data(), nf, {}, "failures/t_s");
    append_rows(fr.get(), string_type.get(), reasons.data(), nf, {}, "failures/reason");
    datasets.clear();
    index.reset();
    stream_key.reset();
    check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush");
    file.reset();
    closed = true;
  }
};

StoreWriter::StoreWriter(const std::filesystem::path& file, const StoreLayout& layout)
    : impl_(std::make_unique<Impl>()) {
  static const SilenceHdf5 silence;
  impl_->layout = layout;
  impl_->fields = fields(layout);
  Handle fcpl = no_times_plist(H5P_FILE_CREATE);
  (void)fcpl;
  impl_->file = Handle(check(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                             "cannot create " + file.string()),
                       H5Fclose);
  const hid_t f = impl_->file.get();
  write_string_attribute(f, "format", kStoreFormat);
  write_string_attribute(f, "level", to_string(layout.level));
  write_string_attribute(f, "system", layout.system);
  write_scalar_attribute<std::uint64_t>(f, "seed", H5T_STD_U64LE, layout.seed);
  write_scalar_attribute<std::int64_t>(f, "first_sample", H5T_STD_I64LE, layout.first_sample);
  write_scalar_attribute<std::int64_t>(f, "end_sample", H5T_STD_I64LE, layout.end_sample);
  write_string_attribute(f, "description", layout.description.dump());
  write_string_attribute(f, "provenance", layout.provenance);
  write_string_attribute(f, "shape",
                         Json{{"n", layout.n},
                              {"n_nav", layout.n_nav},
                              {"n_report", layout.n_report},
                              {"n_dv", layout.n_dv},
                              {"key_times", layout.key_times},
                              {"maneuvers", layout.maneuvers},
                              {"grid_points", layout.grid_points},
                              {"counters", layout.counters}}
                             .dump());
  impl_->index = create_rows(f, "index", {}, H5T_STD_I64LE, kStoreChunkRows, false);
  impl_->stream_key = create_rows(f, "stream_key", {2}, H5T_STD_U64LE, kStoreChunkRows, false);
  for (const Field& field : impl_->fields) {
    impl_->datasets.push_back(
        create_rows(f, field.path, field.inner, H5T_IEEE_F64LE, kStoreChunkRows, true));
  }
}

StoreWriter::~StoreWriter() {
  try {
    if (impl_) impl_->finish();
  } catch (...) {  // NOLINT(bugprone-empty-catch): close() reports; a destructor must not throw
  }
}

void StoreWriter::append(const SampleRecord& record) {
  // Check the shape now (a wrong record is refused here, not at the flush).
  std::vector<double> probe;
  for (const Field& f : impl_->fields) {
    probe.resize(f.row_size());
    f.get(record, probe.data());
  }
  impl_->pending.push_back(record);
  impl_->pending.back().covariances = SampleCovariances{};
  if (impl_->layout.level != StoreLevel::kFull) impl_->pending.back().grid.clear();
  ++rows_;
  if (static_cast<long>(impl_->pending.size()) == kStoreChunkRows) impl_->flush();
}

void StoreWriter::append_failures(const std::vector<SampleFailure>& failures) {
  impl_->failures.insert(impl_->failures.end(), failures.begin(), failures.end());
}

void StoreWriter::close() { impl_->finish(); }

// --- Reader -------------------------------------------------------------------------------------

struct StoreReader::Impl {
  StoreLayout layout;
  std::vector<Field> fields;
  Handle file;
  long rows = 0;
};

StoreReader::StoreReader(const std::filesystem::path& file) : impl_(std::make_unique<Impl>()) {
  static const SilenceHdf5 silence;
  if (H5Fis_hdf5(file.c_str()) <= 0) {
    throw std::runtime_error(file.string() + " is not an HDF5 file");
  }
  impl_->file = Handle(
      check(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open " + file.string()),
      H5Fclose);
  const hid_t f = impl_->file.get();
  if (read_string_attribute(f, "format") != kStoreFormat) {
    throw std::runtime_error(file.string() + " is not a sample store of format " + kStoreFormat);
  }
  StoreLayout& L = impl_->layout;
  const auto level = parse_store_level(read_string_attribute(f, "level"));
  if (!level) throw std::runtime_error(file.string() + ": unknown store level");
  L.level = *level;
  L.system = read_string_attribute(f, "system");
  L.seed = read_scalar_attribute<std::uint64_t>(f, "seed", H5T_NATIVE_UINT64);
  L.first_sample = read_scalar_attribute<std::int64_t>(f, "first_sample", H5T_NATIVE_INT64);
  L.end_sample = read_scalar_attribute<std::int64_t>(f, "end_sample", H5T_NATIVE_INT64);
  L.description = Json::parse(read_string_attribute(f, "description"));
  L.provenance = read_string_attribute(f, "provenance");
  const Json shape = Json::parse(read_string_attribute(f, "shape"));
  L.n = shape.at("n").get<Eigen::Index>();
  L.n_nav = shape.at("n_nav").get<Eigen::Index>();
  L.n_report = shape.at("n_report").get<Eigen::Index>();
  L.n_dv = shape.at("n_dv").get<Eigen::Index>();
  L.key_times = shape.at("key_times").get<std::size_t>();
  L.maneuvers = shape.at("maneuvers").get<std::size_t>();
  L.grid_points = shape.at("grid_points").get<std::size_t>();
  L.counters = shape.at("counters").get<std::size_t>();
  impl_->fields = fields(L);
  impl_->rows = static_cast<long>(dataset_rows(f, "index"));
}

StoreReader::~StoreReader() = default;

const StoreLayout& StoreReader::layout() const { return impl_->layout; }

long StoreReader::rows() const { return impl_->rows; }

std::vector<SampleRecord> StoreReader::read(long first, long count) const {
  if (first < 0 || count < 0 || first + count > impl_->rows) {
    throw std::out_of_range("StoreReader::read: rows [" + std::to_string(first) + ", " +
                            std::to_string(first + count) + ") of " + std::to_string(impl_->rows));
  }
  const auto rows = static_cast<hsize_t>(count);
  std::vector<SampleRecord> out(static_cast<std::size_t>(count));
  std::vector<std::int64_t> idx(rows);
  read_rows(impl_->file.get(), "index", H5T_NATIVE_INT64, idx.data(), static_cast<hsize_t>(first),
            rows, {});
  for (hsize_t r = 0; r < rows; ++r) out[r].index = idx[r];
  std::vector<double> buffer;
  for (const Field& f : impl_->fields) {
    const hsize_t size = f.row_size();
    buffer.assign(rows * size, 0.0);
    read_rows(impl_->file.get(), f.path, H5T_NATIVE_DOUBLE, buffer.data(),
              static_cast<hsize_t>(first), rows, f.inner);
    for (hsize_t r = 0; r < rows; ++r) f.set(out[r], buffer.data() + r * size);
  }
  return out;
}

std::vector<SampleFailure> StoreReader::failures() const {
  const hid_t f = impl_->file.get();
  const hsize_t nf = dataset_rows(f, "failures/index");
  std::vector<std::int64_t> idx(nf);
  std::vector<double> t(nf);
  std::vector<char*> reasons(nf, nullptr);
  read_rows(f, "failures/index", H5T_NATIVE_INT64, idx.data(), 0, nf, {});
  read_rows(f, "failures/t_s", H5T_NATIVE_DOUBLE, t.data(), 0, nf, {});
  Handle string_type = vlen_string_type();
  read_rows(f, "failures/reason", string_type.get(), reasons.data(), 0, nf, {});
  std::vector<SampleFailure> out;
  for (hsize_t k = 0; k < nf; ++k) {
    out.push_back({idx[k], t[k], reasons[k] != nullptr ? reasons[k] : ""});
    H5free_memory(reasons[k]);
  }
  return out;
}

void concatenate_stores(const std::vector<std::filesystem::path>& inputs,
                        const std::filesystem::path& out, const StoreLayout& layout) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = out;
  tmp += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  try {
    StoreWriter writer(tmp, layout);
    for (const std::filesystem::path& in : inputs) {
      const StoreReader reader(in);
      if (!reader.layout().compatible(layout)) {
        throw std::invalid_argument(in.string() +
                                    " is a store of another run (level, system, seed or layout)");
      }
      for (long first = 0; first < reader.rows(); first += kStoreChunkRows) {
        for (const SampleRecord& r :
             reader.read(first, std::min(kStoreChunkRows, reader.rows() - first))) {
          writer.append(r);
        }
      }
      writer.append_failures(reader.failures());
    }
    writer.close();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp.string() + ": " + ec.message());
}

}  // namespace lincov_mc::montecarlo
