#include "gnuplot.hpp"

#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::validation {
namespace internal {
namespace {

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// True if `s` at `pos` starts with `word` preceded by a character that ends an attribute name
/// (space, tab, newline), so "id=" does not match inside "grid=" or "xlink:href=" inside "href=".
bool attribute_at(const std::string& s, std::size_t pos, const std::string& word) {
  if (s.compare(pos, word.size(), word) != 0) return false;
  if (pos == 0) return true;
  const char before = s[pos - 1];
  return before == ' ' || before == '\t' || before == '\n' || before == '\r';
}

}  // namespace

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string gp_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

std::string html_escape(const std::string& s) { return core::escape_html(s); }

std::string prefix_svg_ids(const std::string& svg, const std::string& prefix) {
  std::string out;
  out.reserve(svg.size() + svg.size() / 8);
  std::size_t i = 0;
  std::map<std::string, int> seen;
  while (i < svg.size()) {
    bool is_id = false;
    // `id='X'`, `href='#X'` (also as xlink:href) and `url(#X)`: insert the prefix before X.
    std::size_t skip = 0;
    if (attribute_at(svg, i, "id=") && i + 3 < svg.size() &&
        (svg[i + 3] == '\'' || svg[i + 3] == '"')) {
      skip = 4;
      is_id = svg.find(svg[i + 3], i + 4) != std::string::npos;
    } else if ((attribute_at(svg, i, "href=") || attribute_at(svg, i, "xlink:href=")) &&
               svg.compare(i + (svg[i] == 'x' ? 11 : 5) + 1, 1, "#") == 0) {
      skip = (svg[i] == 'x' ? 11 : 5) + 2;
    } else if (svg.compare(i, 5, "url(#") == 0) {
      skip = 5;
    }
    if (skip > 0) {
      out.append(svg, i, skip);
      out += prefix;
      i += skip;
      if (is_id) {
        // gnuplot writes some ids twice (an opaque key redraws its entries): a repeat gets a
        // suffix, so the page's ids stay unique; references keep meaning the first.
        const std::size_t close = svg.find(svg[i - 1], i);
        const std::string id = svg.substr(i, close - i);
        out += id;
        if (const int n = ++seen[id]; n > 1) {
          out += '-';
          out += std::to_string(n);
        }
        i = close;
      }
    } else {
      out += svg[i++];
    }
  }
  return out;
}

std::optional<std::string> run_gnuplot(const std::string& gnuplot, const std::string& body,
                                       int width, int height, const std::string& id_prefix,
                                       std::string& error) {
  std::error_code ec;
  std::string tmpl = (std::filesystem::temp_directory_path(ec) / "lincov_mc_plot_XXXXXX").string();
  if (ec || ::mkdtemp(tmpl.data()) == nullptr) {
    error = "cannot create a temporary folder for gnuplot";
    return std::nullopt;
  }
  const std::filesystem::path dir(tmpl);
  const std::filesystem::path script = dir / "plot.gp";
  const std::filesystem::path svg = dir / "plot.svg";
  const std::filesystem::path log = dir / "gnuplot.log";
  {
    std::ofstream out(script);
    out << "set terminal svg size " << width << "," << height
        << " noenhanced font 'sans,11' background rgb 'white'\n"
        << "set output " << gp_string(svg.string()) << "\n"
        << body << "\nunset output\n";
  }
  // The script is loaded from a file, so the pipe carries one line: a gnuplot error cannot leave
  // us writing into a closed pipe.
  const std::string cmd = shell_quote(gnuplot) + " >/dev/null 2>" + shell_quote(log.string());
  std::optional<std::string> result;
  if (FILE* pipe = ::popen(cmd.c_str(), "w")) {
    const std::string line = "load " + gp_string(script.string()) + "\n";
    std::fputs(line.c_str(), pipe);
    const int status = ::pclose(pipe);
    const std::string text = read_file(svg);
    const std::size_t start = text.find("<svg");
    if (status == 0 && start != std::string::npos) {
      result = prefix_svg_ids(text.substr(start), id_prefix);
    } else {
      std::string msg = read_file(log);
      if (msg.size() > 300) msg.resize(300);
      error = "gnuplot failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")" +
              (msg.empty() ? "" : ": " + msg);
    }
  } else {
    error = "cannot start gnuplot";
  }
  std::filesystem::remove_all(dir, ec);
  return result;
}

}  // namespace internal

bool gnuplot_available(const std::string& gnuplot) {
  const std::string cmd = internal::shell_quote(gnuplot) + " --version 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return false;
  char buf[128];
  std::string out;
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int status = ::pclose(pipe);
  return status == 0 && out.rfind("gnuplot", 0) == 0;
}

}  // namespace lincov_mc::validation
