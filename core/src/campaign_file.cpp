// The campaign file reader (campaign_file.hpp), on the generic reader of schema.hpp.

#include "lincov_mc/core/campaign_file.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>

#include "lincov_mc/core/schema.hpp"

namespace lincov_mc::core {

namespace {

using schema::Check;
using schema::KeySpec;
using schema::TableReader;
using schema::Type;

constexpr std::array<std::string_view, 3> kFilters = {"ekf", "reference", "iekf"};
constexpr std::array<std::string_view, 3> kStores = {"none", "keytimes", "full"};
// Seeds are TOML numbers read as doubles: integers up to 2^53 are exact.
constexpr double kMaxSeed = 9007199254740992.0;

const std::array<KeySpec, 1> kRootKeys = {KeySpec{.name = "cases", .type = Type::kArrayOfTables}};

const std::array<KeySpec, 3> kCampaignKeys = {
    KeySpec{.name = "name", .type = Type::kName},
    KeySpec{.name = "description", .type = Type::kString, .required = false},
    KeySpec{.name = "store", .type = Type::kEnum, .choices = kStores, .required = false}};

const std::array<KeySpec, 6> kCaseKeys = {
    KeySpec{.name = "name", .type = Type::kName},
    KeySpec{.name = "scenario", .type = Type::kString},
    KeySpec{.name = "filter", .type = Type::kEnum, .choices = kFilters, .required = false},
    KeySpec{.name = "error_scales",
            .type = Type::kNumberList,
            .check = Check::kPositive,
            .lo = 1e-6,
            .hi = 1e6},
    KeySpec{.name = "seeds",
            .type = Type::kNumberList,
            .check = Check::kNonNegative,
            .hi = kMaxSeed,
            .required = false},
    KeySpec{.name = "samples",
            .type = Type::kNumberList,
            .check = Check::kPositive,
            .lo = 4,
            .hi = 1e9}};

std::string read_campaign_text(const std::filesystem::path& path) {
  std::error_code ec;
  std::ifstream in;
  const char* why = nullptr;
  if (!std::filesystem::is_regular_file(path, ec)) {
    why = std::filesystem::exists(path, ec) ? "is not a regular file" : "does not exist";
  } else {
    in.open(path, std::ios::binary);
    if (!in) why = "cannot be read";
  }
  if (why != nullptr) {
    throw InputError({path.string(), 0, 0}, "", "a readable TOML campaign file", why,
                     fmt::format("cannot open the campaign file: it {}", why));
  }
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The list's elements as integers (each must be one).
template <typename T>
std::vector<T> integers(const TableReader& t, std::string_view key, std::vector<double> values) {
  std::vector<T> out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] != std::floor(values[i])) {
      t.context().fail(fmt::format("{}[{}]", t.key_path(key), i), "an integer",
                       fmt::format("{:g}", values[i]));
    }
    out.push_back(static_cast<T>(values[i]));
  }
  return out;
}

/// A number as a folder name: 0.001 → "0.001", 1e-06 → "1e-06".
std::string label(double v) { return fmt::format("{:g}", v); }

}  // namespace

Campaign load_campaign(const std::filesystem::path& path) {
  const std::string shown = path.string();
  const std::string text = read_campaign_text(path);
  toml::table root;
  try {
    root = toml::parse(std::string_view(text), std::string_view(shown));
  } catch (const toml::parse_error& e) {
    const std::string description(e.description());
    throw InputError(
        {shown, static_cast<int>(e.source().begin.line), static_cast<int>(e.source().begin.column)},
        "", "valid TOML", description, fmt::format("TOML syntax error: {}", description));
  }
  schema::Context ctx(shown);
  const std::array<std::string, 1> children = {"campaign"};
  const TableReader top(ctx, root, "", kRootKeys, children);
  const TableReader info = top.child("campaign", kCampaignKeys, {});
  Campaign c;
  c.source_path = path;
  c.name = info.string("name");
  if (info.has("description")) c.description = info.string("description");
  if (info.has("store")) c.store = info.string("store");
  const std::vector<TableReader> entries = top.tables("cases", kCaseKeys);
  if (entries.empty()) top.fail_missing("cases", "at least one [[cases]] entry");
  std::set<std::string> names;
  std::set<std::string> ids;
  for (const TableReader& e : entries) {
    const std::string name = e.string("name");
    if (!names.insert(name).second) {
      e.fail_key("name", "a name no other [[cases]] entry has", "\"" + name + "\" again");
    }
    const std::string scenario = e.string("scenario");
    if (scenario.empty()) e.fail_key("scenario", "a scenario file path", "\"\"");
    std::filesystem::path file = scenario;
    if (file.is_relative()) file = path.parent_path() / file;
    const std::string filter = e.has("filter") ? e.string("filter") : std::string();
    const std::vector<double> scales = e.number_list("error_scales");
    const std::vector<std::uint64_t> seeds =
        e.has("seeds") ? integers<std::uint64_t>(e, "seeds", e.number_list("seeds"))
                       : std::vector<std::uint64_t>{1};
    const std::vector<long> samples = integers<long>(e, "samples", e.number_list("samples"));
    for (const double k : scales) {
      for (const std::uint64_t seed : seeds) {
        for (const long n : samples) {
          CampaignCase cc;
          cc.family = name;
          cc.scenario = file.lexically_normal();
          cc.filter = filter;
          cc.error_scale = k;
          cc.seed = seed;
          cc.samples = n;
          cc.where = e.location();
          cc.id = fmt::format("{}-K{}-seed{}-N{}", name, label(k), seed, n);
          if (!ids.insert(cc.id).second) {
            e.fail_key("error_scales", "each case once", "case " + cc.id + " twice");
          }
          c.cases.push_back(std::move(cc));
        }
      }
    }
  }
  return c;
}

}  // namespace lincov_mc::core
