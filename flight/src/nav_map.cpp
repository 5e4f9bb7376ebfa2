// m(x) and M_x of the 6-DOF rendezvous (nav_map.hpp).

#include "lincov_mc/flight/nav_map.hpp"

#include <stdexcept>

namespace lincov_mc::flight {

core::StateLayout rendezvous_truth_layout_for_nav_map(int features) {
  core::StateLayout l;
  l.add_vector("object.r", 3).add_vector("object.v", 3).add_attitude("object.q");
  l.add_vector("object.w", 3).add_vector("chaser.r", 3).add_vector("chaser.v", 3);
  l.add_attitude("chaser.q").add_vector("chaser.w", 3);
  l.add_vector("p.gyro", 9).add_vector("p.starcam", 3).add_vector("p.optrk", 3);
  l.add_vector("p.torque", 9).add_vector("p.dv", 9).add_vector("p.atm", 2);
  l.add_vector("p.aero_o", 11).add_vector("p.aero_c", 11);
  for (int k = 0; k < features; ++k) l.add_vector("p.featr" + std::to_string(k), 3);
  return l;
}

NavMap::NavMap(const core::StateLayout& truth_layout) : truth_(truth_layout) {
  const core::StateLayout& nav = rendezvous_nav_layout();
  // (navigation block, truth block, offset inside the truth block)
  const std::vector<std::pair<std::string, std::string>> map = {
      {"object.r", "object.r"}, {"object.v", "object.v"},     {"object.q", "object.q"},
      {"object.w", "object.w"}, {"chaser.r", "chaser.r"},     {"chaser.v", "chaser.v"},
      {"chaser.q", "chaser.q"}, {"gyro.f", "p.gyro"},         {"gyro.eps", "p.gyro"},
      {"gyro.b", "p.gyro"},     {"starcam.eps", "p.starcam"}, {"optrk.eps", "p.optrk"},
      {"dv.f", "p.dv"},         {"dv.eps", "p.dv"},           {"dv.b", "p.dv"}};
  int group_offset = 0;
  std::string last_group;
  for (const auto& [nav_name, group_name] : map) {
    const core::StateBlock& nb = nav.block(nav_name);
    // A truth layout that names the block as the navigation layout does (truth/'s
    // RendezvousTruth: "gyro.f", ...) supplies it whole; otherwise it is a slice of the group.
    const std::string& truth_name = truth_.contains(nav_name) ? nav_name : group_name;
    const core::StateBlock& tb = truth_.block(truth_name);
    group_offset = (truth_name == last_group) ? group_offset + nb.size : 0;
    last_group = truth_name;
    if (nb.kind != tb.kind || group_offset + nb.size > tb.size) {
      throw std::invalid_argument("NavMap: truth block '" + truth_name + "' (size " +
                                  std::to_string(tb.size) + ") cannot supply navigation block '" +
                                  nav_name + "'");
    }
    pairs_.push_back({nb.offset, tb.offset + group_offset, nb.size, nb.error_offset,
                      tb.error_offset + group_offset, nb.error_size});
  }
}

Eigen::MatrixXd NavMap::jacobian() const {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(NavIndex::kErrorSize, truth_.error_size());
  for (const Pair& p : pairs_) {
    M.block(p.nav_error, p.truth_error, p.error_size, p.error_size).setIdentity();
  }
  return M;
}

}  // namespace lincov_mc::flight
