#include "lincov_mc/montecarlo/run_sums.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "lincov_mc/montecarlo/consistency.hpp"

namespace lincov_mc::montecarlo {

namespace {

constexpr std::uint64_t kSumsMagic = 0x314d55534d434c4cULL;  // "LLCMSUM1", little-endian
/// 2: NEES sums per key time and block, the diverged samples, exact counter totals.
constexpr std::uint64_t kSumsVersion = 2;

void size_check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("RunSums: ") + what + " of another shape");
}

/// The canonical terms of the exact value (exact_sum.hpp): equal sums give equal bytes, however
/// their addends were ordered (threads, blocks, a resume).
void write_sum(BinaryWriter& w, const ExactSum& s) {
  const bool special = s.special() != 0.0 || std::isnan(s.special());
  w.f64s(special ? std::vector<double>{} : s.canonical_terms());
  w.f64(s.special());
}

ExactSum read_sum(BinaryReader& r) {
  std::vector<double> partials = r.f64s();
  const double special = r.f64();
  return ExactSum::from_raw(std::move(partials), special);
}

void write_matrix(BinaryWriter& w, const ExactSumMatrix& m) {
  w.i64(m.rows());
  w.i64(m.cols());
  for (Eigen::Index k = 0; k < m.rows() * m.cols(); ++k) write_sum(w, m.element(k));
}

ExactSumMatrix read_matrix(BinaryReader& r) {
  const std::int64_t rows = r.i64();
  const std::int64_t cols = r.i64();
  if (rows < 0 || cols < 0 || rows > 100000 || cols > 100000) {
    throw std::runtime_error("sums: implausible matrix size");
  }
  ExactSumMatrix m(rows, cols);
  for (Eigen::Index k = 0; k < rows * cols; ++k) m.element(k) = read_sum(r);
  return m;
}

void write_vector(BinaryWriter& w, const Eigen::VectorXd& v) {
  w.u64(static_cast<std::uint64_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) w.f64(v(i));
}

Eigen::VectorXd read_vector(BinaryReader& r) {
  const std::vector<double> v = [&] {
    // Same layout as f64s(): a count, then the doubles.
    return r.f64s();
  }();
  return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void add_nees(NeesSums& sums, const Eigen::VectorXd& de, const Eigen::MatrixXd& P_hat,
              bool& beyond) {
  const NormalizedError e = normalized_error_squared(de, P_hat);
  sums.nees.add(e.value);
  sums.dof += e.dof;
  if (e.value > divergence_threshold(e.dof)) {
    ++sums.beyond_threshold;
    beyond = true;
  }
}

void add_nees(NeesSums& s, const NeesSums& o) {
  s.nees.add(o.nees);
  s.dof += o.dof;
  s.beyond_threshold += o.beyond_threshold;
}

void write_nees(BinaryWriter& w, const NeesSums& s) {
  write_sum(w, s.nees);
  w.i64(s.dof);
  w.i64(s.beyond_threshold);
}

NeesSums read_nees(BinaryReader& r) {
  NeesSums s;
  s.nees = read_sum(r);
  s.dof = r.i64();
  s.beyond_threshold = r.i64();
  return s;
}

}  // namespace

// --- MomentSums ---------------------------------------------------------------------------------

MomentSums::MomentSums(Eigen::Index dim)
    : dim_(dim),
      s1_(static_cast<std::size_t>(dim)),
      s2_(static_cast<std::size_t>(dim * (dim + 1) / 2)) {}

void MomentSums::add(const Eigen::VectorXd& v) {
  if (v.size() != dim_) {
    throw std::invalid_argument("MomentSums::add: vector of size " + std::to_string(v.size()) +
                                ", expected " + std::to_string(dim_));
  }
  std::size_t k = 0;
  for (Eigen::Index i = 0; i < dim_; ++i) {
    const double vi = v(i);
    s1_[static_cast<std::size_t>(i)].add(vi);
    for (Eigen::Index j = i; j < dim_; ++j) s2_[k++].add(vi * v(j));
  }
}

void MomentSums::add(const MomentSums& other) {
  if (other.dim_ != dim_) throw std::invalid_argument("MomentSums::add: sums of another size");
  for (std::size_t i = 0; i < s1_.size(); ++i) s1_[i].add(other.s1_[i]);
  for (std::size_t k = 0; k < s2_.size(); ++k) s2_[k].add(other.s2_[k]);
}

void MomentSums::mean_cov(long n, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) const {
  mean = Eigen::VectorXd::Zero(dim_);
  cov = Eigen::MatrixXd::Zero(dim_, dim_);
  if (n <= 0) return;
  const double N = static_cast<double>(n);
  Eigen::VectorXd s1(dim_);
  for (Eigen::Index i = 0; i < dim_; ++i) {
    s1(i) = s1_[static_cast<std::size_t>(i)].value();
    mean(i) = s1(i) / N;
  }
  if (n < 2) return;
  const double dof = static_cast<double>(n - 1);
  std::size_t k = 0;
  for (Eigen::Index i = 0; i < dim_; ++i) {
    for (Eigen::Index j = i; j < dim_; ++j) {
      ExactSum c = s2_[k++];
      const double p = mean(i) * s1(j);
      c.add(-p);
      c.add(-std::fma(mean(i), s1(j), -p));  // the product's rounding error, exactly
      cov(i, j) = c.value() / dof;
      cov(j, i) = cov(i, j);
    }
  }
}

void MomentSums::clear() {
  for (ExactSum& s : s1_) s.clear();
  for (ExactSum& s : s2_) s.clear();
}

void MomentSums::write(BinaryWriter& w) const {
  w.i64(dim_);
  for (const ExactSum& s : s1_) write_sum(w, s);
  for (const ExactSum& s : s2_) write_sum(w, s);
}

MomentSums MomentSums::read(BinaryReader& r) {
  const std::int64_t dim = r.i64();
  if (dim < 0 || dim > 100000) throw std::runtime_error("sums: implausible vector size");
  MomentSums m(dim);
  for (ExactSum& s : m.s1_) s = read_sum(r);
  for (ExactSum& s : m.s2_) s = read_sum(r);
  return m;
}

// --- RunSums ------------------------------------------------------------------------------------

RunSums RunSums::zero(Eigen::Index n, Eigen::Index n_nav, Eigen::Index n_report,
                      std::size_t key_times, const std::vector<Eigen::Index>& dv_sizes,
                      std::size_t grid_points, std::size_t counters,
                      std::vector<std::pair<Eigen::Index, Eigen::Index>> nav_blocks) {
  for (const auto& [offset, size] : nav_blocks) {
    if (offset < 0 || size < 0 || offset + size > n_nav) {
      throw std::invalid_argument("RunSums::zero: a navigation block outside the state");
    }
  }
  RunSums s;
  s.nav_blocks = std::move(nav_blocks);
  s.dx0 = MomentSums(n);
  s.de0 = MomentSums(n_nav);
  KeyTimeSums k{MomentSums(n),
                MomentSums(n_nav),
                MomentSums(n_nav),
                MomentSums(n_report),
                MomentSums(n_report),
                MomentSums(n_report),
                ExactSumMatrix(n_nav, n_nav),
                ExactSumMatrix(n_report, n_report),
                NeesSums{},
                std::vector<NeesSums>(s.nav_blocks.size())};
  s.key_times.assign(key_times, k);
  for (const Eigen::Index d : dv_sizes) s.maneuvers.push_back({MomentSums(d), MomentSums(d)});
  GridSums g{MomentSums(n_report), MomentSums(n_report), MomentSums(n_report),
             ExactSumMatrix(n_report, n_report)};
  s.grid.assign(grid_points, g);
  s.counters.assign(counters, CounterSums{});
  return s;
}

void RunSums::add(const SampleRecord& r) {
  size_check(r.key_times.size() == key_times.size() &&
                 r.covariances.key_P_hat.size() == key_times.size() &&
                 r.covariances.key_report_P_hat.size() == key_times.size(),
             "a sample's key times");
  size_check(r.maneuvers.size() == maneuvers.size(), "a sample's maneuvers");
  size_check(r.grid.size() == grid.size() && r.covariances.grid_report_P_hat.size() == grid.size(),
             "a sample's grid");
  size_check(r.counters.size() == static_cast<Eigen::Index>(counters.size()),
             "a sample's counters");
  dx0.add(r.dx0);
  de0.add(r.de0);
  bool diverged_here = false;
  for (std::size_t k = 0; k < key_times.size(); ++k) {
    const KeyTimeSample& v = r.key_times[k];
    KeyTimeSums& s = key_times[k];
    s.dx.add(v.dx);
    s.dx_hat.add(v.dx_hat);
    s.de.add(v.de);
    s.report_dx.add(v.report_dx);
    s.report_dx_hat.add(v.report_dx_hat);
    s.report_de.add(v.report_de);
    s.P_hat.add(r.covariances.key_P_hat[k]);
    s.report_P_hat.add(r.covariances.key_report_P_hat[k]);
    const Eigen::MatrixXd& P = r.covariances.key_P_hat[k];
    add_nees(s.nees, v.de, P, diverged_here);
    for (std::size_t b = 0; b < nav_blocks.size(); ++b) {
      const auto [offset, size] = nav_blocks[b];
      bool unused = false;  // divergence is judged on the whole state
      add_nees(s.nees_blocks[b], v.de.segment(offset, size), P.block(offset, offset, size, size),
               unused);
    }
  }
  if (diverged_here) diverged.push_back(r.index);
  for (std::size_t k = 0; k < maneuvers.size(); ++k) {
    maneuvers[k].commanded.add(r.maneuvers[k].dv_commanded);
    maneuvers[k].applied.add(r.maneuvers[k].dv_applied);
  }
  for (std::size_t k = 0; k < grid.size(); ++k) {
    grid[k].report_dx.add(r.grid[k].report_dx);
    grid[k].report_dx_hat.add(r.grid[k].report_dx_hat);
    grid[k].report_de.add(r.grid[k].report_de);
    grid[k].report_P_hat.add(r.covariances.grid_report_P_hat[k]);
  }
  for (std::size_t c = 0; c < counters.size(); ++c) {
    const double v = r.counters(static_cast<Eigen::Index>(c));
    counters[c].total.add(v);
    if (v > 0.0) ++counters[c].samples_with_any;
    counters[c].max = std::max(counters[c].max, v);
  }
  ++samples;
}

void RunSums::add(const RunSums& o) {
  size_check(o.key_times.size() == key_times.size(), "key times");
  size_check(o.maneuvers.size() == maneuvers.size(), "maneuvers");
  size_check(o.grid.size() == grid.size(), "grid");
  size_check(o.counters.size() == counters.size(), "counters");
  size_check(o.nav_blocks == nav_blocks, "navigation blocks");
  dx0.add(o.dx0);
  de0.add(o.de0);
  for (std::size_t k = 0; k < key_times.size(); ++k) {
    KeyTimeSums& s = key_times[k];
    const KeyTimeSums& t = o.key_times[k];
    s.dx.add(t.dx);
    s.dx_hat.add(t.dx_hat);
    s.de.add(t.de);
    s.report_dx.add(t.report_dx);
    s.report_dx_hat.add(t.report_dx_hat);
    s.report_de.add(t.report_de);
    s.P_hat.add(t.P_hat);
    s.report_P_hat.add(t.report_P_hat);
    add_nees(s.nees, t.nees);
    for (std::size_t b = 0; b < nav_blocks.size(); ++b)
      add_nees(s.nees_blocks[b], t.nees_blocks[b]);
  }
  for (std::size_t k = 0; k < maneuvers.size(); ++k) {
    maneuvers[k].commanded.add(o.maneuvers[k].commanded);
    maneuvers[k].applied.add(o.maneuvers[k].applied);
  }
  for (std::size_t k = 0; k < grid.size(); ++k) {
    grid[k].report_dx.add(o.grid[k].report_dx);
    grid[k].report_dx_hat.add(o.grid[k].report_dx_hat);
    grid[k].report_de.add(o.grid[k].report_de);
    grid[k].report_P_hat.add(o.grid[k].report_P_hat);
  }
  for (std::size_t c = 0; c < counters.size(); ++c) {
    counters[c].total.add(o.counters[c].total);
    counters[c].samples_with_any += o.counters[c].samples_with_any;
    counters[c].max = std::max(counters[c].max, o.counters[c].max);
  }
  samples += o.samples;
  failures.insert(failures.end(), o.failures.begin(), o.failures.end());
  diverged.insert(diverged.end(), o.diverged.begin(), o.diverged.end());
  sort_failures();
}

void RunSums::sort_failures() {
  std::sort(failures.begin(), failures.end(),
            [](const SampleFailure& a, const SampleFailure& b) { return a.index < b.index; });
  std::sort(diverged.begin(), diverged.end());
}

void RunSums::clear() {
  samples = 0;
  dx0.clear();
  de0.clear();
  for (KeyTimeSums& k : key_times) {
    k.dx.clear();
    k.dx_hat.clear();
    k.de.clear();
    k.report_dx.clear();
    k.report_dx_hat.clear();
    k.report_de.clear();
    k.P_hat.clear();
    k.report_P_hat.clear();
    k.nees = NeesSums{};
    for (NeesSums& b : k.nees_blocks) b = NeesSums{};
  }
  for (ManeuverSums& m : maneuvers) {
    m.commanded.clear();
    m.applied.clear();
  }
  for (GridSums& g : grid) {
    g.report_dx.clear();
    g.report_dx_hat.clear();
    g.report_de.clear();
    g.report_P_hat.clear();
  }
  for (CounterSums& c : counters) c = CounterSums{};
  failures.clear();
  diverged.clear();
}

bool RunSums::same_shape(const RunSums& o) const {
  if (dx0.dim() != o.dx0.dim() || de0.dim() != o.de0.dim() ||
      key_times.size() != o.key_times.size() || maneuvers.size() != o.maneuvers.size() ||
      grid.size() != o.grid.size() || counters.size() != o.counters.size() ||
      nav_blocks != o.nav_blocks) {
    return false;
  }
  for (std::size_t k = 0; k < key_times.size(); ++k) {
    if (key_times[k].report_dx.dim() != o.key_times[k].report_dx.dim()) return false;
  }
  for (std::size_t k = 0; k < maneuvers.size(); ++k) {
    if (maneuvers[k].commanded.dim() != o.maneuvers[k].commanded.dim()) return false;
  }
  return true;
}

void RunSums::write(BinaryWriter& w) const {
  w.u64(kSumsMagic);
  w.u64(kSumsVersion);
  w.i64(samples);
  dx0.write(w);
  de0.write(w);
  w.u64(nav_blocks.size());
  for (const auto& [offset, size] : nav_blocks) {
    w.i64(offset);
    w.i64(size);
  }
  w.u64(key_times.size());
  for (const KeyTimeSums& k : key_times) {
    k.dx.write(w);
    k.dx_hat.write(w);
    k.de.write(w);
    k.report_dx.write(w);
    k.report_dx_hat.write(w);
    k.report_de.write(w);
    write_matrix(w, k.P_hat);
    write_matrix(w, k.report_P_hat);
    write_nees(w, k.nees);
    for (const NeesSums& b : k.nees_blocks) write_nees(w, b);
  }
  w.u64(maneuvers.size());
  for (const ManeuverSums& m : maneuvers) {
    m.commanded.write(w);
    m.applied.write(w);
  }
  w.u64(grid.size());
  for (const GridSums& g : grid) {
    g.report_dx.write(w);
    g.report_dx_hat.write(w);
    g.report_de.write(w);
    write_matrix(w, g.report_P_hat);
  }
  w.u64(counters.size());
  for (const CounterSums& c : counters) {
    write_sum(w, c.total);
    w.i64(c.samples_with_any);
    w.f64(c.max);
  }
  w.u64(failures.size());
  for (const SampleFailure& f : failures) write_failure(w, f);
  w.u64(diverged.size());
  for (const long i : diverged) w.i64(i);
}

RunSums RunSums::read(BinaryReader& r) {
  if (r.u64() != kSumsMagic) throw std::runtime_error("not a lincov-mc sums encoding");
  const std::uint64_t version = r.u64();
  if (version != kSumsVersion) {
    throw std::runtime_error(
        "sums encoding version " + std::to_string(version) + ", expected " +
        std::to_string(kSumsVersion) +
        (version < kSumsVersion
             ? " (written by an older lincov-mc, before the NEES/NIS consistency sums: rerun the "
               "shard with this version; shards of different versions cannot be merged)"
             : " (written by a newer lincov-mc)"));
  }
  RunSums s;
  s.samples = r.i64();
  s.dx0 = MomentSums::read(r);
  s.de0 = MomentSums::read(r);
  const std::uint64_t nb = r.u64();
  if (nb > 100000) throw std::runtime_error("sums: implausible navigation block count");
  for (std::uint64_t b = 0; b < nb; ++b) {
    const std::int64_t offset = r.i64();
    const std::int64_t size = r.i64();
    if (offset < 0 || size < 0 || offset + size > s.de0.dim()) {
      throw std::runtime_error("sums: a navigation block outside the state");
    }
    s.nav_blocks.emplace_back(offset, size);
  }
  const std::uint64_t nk = r.u64();
  if (nk > 1000000) throw std::runtime_error("sums: implausible key-time count");
  for (std::uint64_t k = 0; k < nk; ++k) {
    KeyTimeSums t;
    t.dx = MomentSums::read(r);
    t.dx_hat = MomentSums::read(r);
    t.de = MomentSums::read(r);
    t.report_dx = MomentSums::read(r);
    t.report_dx_hat = MomentSums::read(r);
    t.report_de = MomentSums::read(r);
    t.P_hat = read_matrix(r);
    t.report_P_hat = read_matrix(r);
    t.nees = read_nees(r);
    for (std::uint64_t b = 0; b < nb; ++b) t.nees_blocks.push_back(read_nees(r));
    s.key_times.push_back(std::move(t));
  }
  const std::uint64_t nm = r.u64();
  if (nm > 1000000) throw std::runtime_error("sums: implausible maneuver count");
  for (std::uint64_t k = 0; k < nm; ++k) {
    ManeuverSums m;
    m.commanded = MomentSums::read(r);
    m.applied = MomentSums::read(r);
    s.maneuvers.push_back(std::move(m));
  }
  const std::uint64_t ng = r.u64();
  if (ng > 10000000) throw std::runtime_error("sums: implausible grid size");
  for (std::uint64_t k = 0; k < ng; ++k) {
    GridSums g;
    g.report_dx = MomentSums::read(r);
    g.report_dx_hat = MomentSums::read(r);
    g.report_de = MomentSums::read(r);
    g.report_P_hat = read_matrix(r);
    s.grid.push_back(std::move(g));
  }
  const std::uint64_t nc = r.u64();
  if (nc > 100000) throw std::runtime_error("sums: implausible counter count");
  for (std::uint64_t c = 0; c < nc; ++c) {
    CounterSums t;
    t.total = read_sum(r);
    t.samples_with_any = r.i64();
    t.max = r.f64();
    s.counters.push_back(t);
  }
  const std::uint64_t nf = r.u64();
  if (nf > 100000000) throw std::runtime_error("sums: implausible failure count");
  for (std::uint64_t f = 0; f < nf; ++f) s.failures.push_back(read_failure(r));
  const std::uint64_t nd = r.u64();
  if (nd > 100000000) throw std::runtime_error("sums: implausible diverged-sample count");
  for (std::uint64_t d = 0; d < nd; ++d) s.diverged.push_back(r.i64());
  return s;
}

// --- Records ------------------------------------------------------------------------------------

void write_record(BinaryWriter& w, const SampleRecord& r) {
  w.i64(r.index);
  write_vector(w, r.dx0);
  write_vector(w, r.de0);
  w.u64(r.key_times.size());
  for (const KeyTimeSample& k : r.key_times) {
    write_vector(w, k.dx);
    write_vector(w, k.dx_hat);
    write_vector(w, k.de);
    write_vector(w, k.report_dx);
    write_vector(w, k.report_dx_hat);
    write_vector(w, k.report_de);
  }
  w.u64(r.maneuvers.size());
  for (const ManeuverSample& m : r.maneuvers) {
    write_vector(w, m.dv_commanded);
    write_vector(w, m.dv_applied);
  }
  w.u64(r.grid.size());
  for (const GridSample& g : r.grid) {
    write_vector(w, g.report_dx);
    write_vector(w, g.report_dx_hat);
    write_vector(w, g.report_de);
  }
  write_vector(w, r.counters);
}

SampleRecord read_record(BinaryReader& r) {
  SampleRecord s;
  s.index = r.i64();
  s.dx0 = read_vector(r);
  s.de0 = read_vector(r);
  const std::uint64_t nk = r.u64();
  if (nk > 1000000) throw std::runtime_error("record: implausible key-time count");
  for (std::uint64_t k = 0; k < nk; ++k) {
    KeyTimeSample v;
    v.dx = read_vector(r);
    v.dx_hat = read_vector(r);
    v.de = read_vector(r);
    v.report_dx = read_vector(r);
    v.report_dx_hat = read_vector(r);
    v.report_de = read_vector(r);
    s.key_times.push_back(std::move(v));
  }
  const std::uint64_t nm = r.u64();
  if (nm > 1000000) throw std::runtime_error("record: implausible maneuver count");
  for (std::uint64_t k = 0; k < nm; ++k) {
    ManeuverSample m;
    m.dv_commanded = read_vector(r);
    m.dv_applied = read_vector(r);
    s.maneuvers.push_back(std::move(m));
  }
  const std::uint64_t ng = r.u64();
  if (ng > 10000000) throw std::runtime_error("record: implausible grid size");
  for (std::uint64_t k = 0; k < ng; ++k) {
    GridSample g;
    g.report_dx = read_vector(r);
    g.report_dx_hat = read_vector(r);
    g.report_de = read_vector(r);
    s.grid.push_back(std::move(g));
  }
  s.counters = read_vector(r);
  return s;
}

void write_failure(BinaryWriter& w, const SampleFailure& f) {
  w.i64(f.index);
  w.f64(f.t_s);
  w.str(f.reason);
}

SampleFailure read_failure(BinaryReader& r) {
  SampleFailure f;
  f.index = r.i64();
  f.t_s = r.f64();
  f.reason = r.str();
  return f;
}

}  // namespace lincov_mc::montecarlo
