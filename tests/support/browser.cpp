#include "browser.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

namespace lincov_mc::testing {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool executable(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

int run(const std::string& command) {
  const int raw = std::system(command.c_str());
  return raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

}  // namespace

std::optional<std::string> find_chromium() {
  if (const char* env = std::getenv("LINCOV_MC_CHROMIUM"); env != nullptr && *env != '\0') {
    return executable(env) ? std::optional<std::string>(env) : std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
      if (executable(p)) return p.string();
    }
  }
  return std::nullopt;
}

BrowserRender render_in_chromium(const std::string& chromium, const fs::path& html,
                                 const std::optional<fs::path>& screenshot, int width, int height) {
  BrowserRender r;
  std::string tmpl = (fs::temp_directory_path() / "lincov_mc_chromium_XXXXXX").string();
  if (::mkdtemp(tmpl.data()) == nullptr) return r;
  const fs::path dir(tmpl);
  const fs::path dom = dir / "dom.html";
  const fs::path log = dir / "stderr.txt";
  const std::string url = "file://" + fs::absolute(html).string();
  // A fresh profile per run: tests running in parallel do not share Chromium's profile lock.
  const std::string common = "timeout 120 " + quote(chromium) +
                             " --headless --no-sandbox --disable-gpu --no-first-run "
                             "--disable-extensions --enable-logging=stderr --v=0 --user-data-dir=" +
                             quote((dir / "profile").string());
  r.exit_status = run(common + " --dump-dom " + quote(url) + " >" + quote(dom.string()) + " 2>" +
                      quote(log.string()) + " </dev/null");
  r.dom = read_all(dom);
  r.log = read_all(log);
  std::istringstream lines(r.log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("CONSOLE") != std::string::npos) r.console_messages.push_back(line);
  }
  if (screenshot) {
    const int status =
        run(common + " --hide-scrollbars --window-size=" + std::to_string(width) + "," +
            std::to_string(height) + " --screenshot=" + quote(screenshot->string()) + " " +
            quote(url) + " >/dev/null 2>>" + quote(log.string()) + " </dev/null");
    if (status != 0) r.exit_status = status;
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
  return r;
}

::testing::AssertionResult EveryPlotDrawn(const std::string& dom,
                                          const std::vector<std::string>& ids) {
  for (const std::string& id : ids) {
    const std::size_t at = dom.find("id=\"" + id + "\"");
    if (at == std::string::npos) {
      return ::testing::AssertionFailure() << "plot " << id << " is not in the DOM";
    }
    const std::size_t end = dom.find("</figure>", at);
    if (dom.substr(at, end - at).find("<svg") == std::string::npos) {
      return ::testing::AssertionFailure() << "plot " << id << " has no SVG in the DOM";
    }
  }
  return ::testing::AssertionSuccess() << ids.size() << " plots drawn";
}

::testing::AssertionResult RenderedWithEveryPlot(const BrowserRender& page,
                                                 const std::vector<std::string>& ids) {
  if (page.exit_status != 0) {
    return ::testing::AssertionFailure() << "chromium exited " << page.exit_status << "\n"
                                         << page.log;
  }
  if (!page.console_messages.empty()) {
    ::testing::AssertionResult r = ::testing::AssertionFailure();
    r << "console messages:\n";
    for (const std::string& line : page.console_messages) r << line << "\n";
    return r;
  }
  const std::string count = "data-plots-rendered=\"" + std::to_string(ids.size()) + "\"";
  if (page.dom.find(count) == std::string::npos) {
    return ::testing::AssertionFailure() << "the page's script did not report " << count;
  }
  return EveryPlotDrawn(page.dom, ids);
}

}  // namespace lincov_mc::testing
