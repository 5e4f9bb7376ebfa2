#include "lincov_mc/core/provenance.hpp"

#include <openssl/evp.h>

#include <array>
#include <chrono>
#include <ctime>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "lincov_mc/core/version.hpp"

namespace lincov_mc::core {

namespace {

using Json = nlohmann::ordered_json;

/// Incremental SHA-256 over OpenSSL's EVP interface.
class Sha256 {
 public:
  Sha256() : ctx_(EVP_MD_CTX_new(), &EVP_MD_CTX_free) {
    if (!ctx_ || EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr) != 1) {
      throw std::runtime_error("SHA-256: OpenSSL initialisation failed");
    }
  }
  void update(const char* data, std::size_t size) {
    if (EVP_DigestUpdate(ctx_.get(), data, size) != 1) {
      throw std::runtime_error("SHA-256: OpenSSL update failed");
    }
  }
  std::string hex() {
    std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
    unsigned int size = 0;
    if (EVP_DigestFinal_ex(ctx_.get(), digest.data(), &size) != 1) {
      throw std::runtime_error("SHA-256: OpenSSL final failed");
    }
    static const char* const kHex = "0123456789abcdef";
    std::string out;
    for (unsigned int i = 0; i < size; ++i) {
      out += kHex[digest[i] >> 4];
      out += kHex[digest[i] & 15];
    }
    return out;
  }

 private:
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx_;
};

const Json& field(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(std::string("provenance: missing field \"") + key + "\"");
  }
  return j.at(key);
}

std::string text(const Json& j, const char* key) {
  const Json& v = field(j, key);
  if (!v.is_string()) {
    throw std::invalid_argument(std::string("provenance: field \"") + key + "\" is not a string");
  }
  return v.get<std::string>();
}

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  Sha256 h;
  h.update(bytes.data(), bytes.size());
  return h.hex();
}

std::string sha256_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  Sha256 h;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.update(buffer.data(), static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw std::runtime_error("cannot read " + file.string());
  return h.hex();
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::array<char, 32> buffer{};
  std::strftime(buffer.data(), buffer.size(), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer.data();
}

Provenance make_provenance(const std::string& command, const std::vector<std::string>& argv,
                           const std::string& scenario_path) {
  Provenance p;
  p.version = kVersion;
  p.revision = kRevision;
  p.command = command;
  p.command_line = argv;
  p.scenario_path = scenario_path;
  if (!scenario_path.empty()) p.scenario_sha256 = sha256_file(scenario_path);
  p.started_utc = utc_now();
  return p;
}

nlohmann::ordered_json to_json(const Provenance& p) {
  Json j;
  j["program"] = p.program;
  j["version"] = p.version;
  j["revision"] = p.revision;
  j["command"] = p.command;
  j["command_line"] = p.command_line;
  j["scenario"] = {{"path", p.scenario_path}, {"sha256", p.scenario_sha256}};
  j["settings"] = p.settings;
  j["started_utc"] = p.started_utc;
  j["finished_utc"] = p.finished_utc;
  return j;
}

Provenance provenance_from_json(const nlohmann::ordered_json& j) {
  Provenance p;
  p.program = text(j, "program");
  p.version = text(j, "version");
  p.revision = text(j, "revision");
  p.command = text(j, "command");
  const Json& argv = field(j, "command_line");
  if (!argv.is_array()) throw std::invalid_argument("provenance: command_line is not an array");
  for (const Json& a : argv) p.command_line.push_back(a.get<std::string>());
  const Json& scenario = field(j, "scenario");
  p.scenario_path = text(scenario, "path");
  p.scenario_sha256 = text(scenario, "sha256");
  p.settings = field(j, "settings");
  if (!p.settings.is_object()) throw std::invalid_argument("provenance: settings is not an object");
  p.started_utc = text(j, "started_utc");
  p.finished_utc = text(j, "finished_utc");
  return p;
}

std::string statistics_mismatch(const Provenance& a, const Provenance& b) {
  if (a.scenario_sha256 != b.scenario_sha256) {
    return "scenario_sha256 (" + a.scenario_sha256 + " vs " + b.scenario_sha256 + ")";
  }
  for (const std::string& key : statistics_settings()) {
    if (key == "scenario_sha256") continue;
    const Json va = a.settings.contains(key) ? a.settings.at(key) : Json();
    const Json vb = b.settings.contains(key) ? b.settings.at(key) : Json();
    if (va != vb) return key + " (" + va.dump() + " vs " + vb.dump() + ")";
  }
  return {};
}

}  // namespace lincov_mc::core
