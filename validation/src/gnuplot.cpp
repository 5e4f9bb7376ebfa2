#include "gnuplot.hpp"

#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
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

/// Appends text[i, next) to `out`, to the end of `text` when next is npos. @return where it
/// stopped.
std::size_t append_up_to(const std::string& text, std::size_t i, std::size_t next,
                         std::string& out) {
  const std::size_t end = next == std::string::npos ? text.size() : next;
  out.append(text, i, end - i);
  return end;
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
    // Only 'i', 'h', 'x' and 'u' start what is rewritten: copy the text up to the next one.
    if (const std::size_t next = svg.find_first_of("ihxu", i); next != i) {
      i = append_up_to(svg, i, next, out);
      continue;
    }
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

std::string compact_svg(const std::string& svg) {
  std::string a;
  a.reserve(svg.size());
  bool line_start = true;
  for (char c : svg) {
    if (line_start && (c == ' ' || c == '\t')) continue;
    line_start = c == '\n';
    a += c;
  }
  // Empty groups, innermost first: repeat until none is left (gnuplot nests at most two deep).
  for (;;) {
    std::string b;
    b.reserve(a.size());
    std::size_t i = 0;
    bool removed = false;
    while (i < a.size()) {
      // Only '<' starts a group: copy the text up to the next one.
      if (const std::size_t next = a.find('<', i); next != i) {
        i = append_up_to(a, i, next, b);
        continue;
      }
      if (a.compare(i, 3, "<g ") == 0 || a.compare(i, 3, "<g>") == 0) {
        const std::size_t close = a.find('>', i);
        if (close != std::string::npos && a[close - 1] != '/') {
          std::size_t j = close + 1;
          while (j < a.size() && (a[j] == ' ' || a[j] == '\t' || a[j] == '\n' || a[j] == '\r')) {
            ++j;
          }
          if (a.compare(j, 4, "</g>") == 0) {
            j += 4;
            if (j < a.size() && a[j] == '\n') ++j;
            i = j;
            removed = true;
            continue;
          }
        }
      }
      b += a[i++];
    }
    a.swap(b);
    if (!removed) break;
  }
  return a;
}

namespace {

bool presentation_attribute(const std::string& name) {
  static const char* const kNames[] = {
      "fill",           "color",           "stroke",           "stroke-width",
      "stroke-linecap", "stroke-linejoin", "stroke-dasharray", "opacity",
      "font-family",    "font-size",       "text-anchor"};
  for (const char* n : kNames) {
    if (name == n) return true;
  }
  return false;
}

/// The CSS declarations of a `<g>`'s attribute text (`a="x" b='y'`), or empty if it holds
/// anything but presentation attributes and a `transform` (or cannot be read); the transform
/// attribute, if any, into `transform` (it stays an attribute).
std::string group_css(const std::string& attrs, std::string& transform) {
  std::string css;
  transform.clear();
  std::size_t i = 0;
  while (i < attrs.size()) {
    while (i < attrs.size() && (attrs[i] == ' ' || attrs[i] == '\t' || attrs[i] == '\n')) ++i;
    if (i >= attrs.size()) break;
    const std::size_t eq = attrs.find('=', i);
    if (eq == std::string::npos || eq + 1 >= attrs.size()) return "";
    const std::string name = attrs.substr(i, eq - i);
    const char quote = attrs[eq + 1];
    if (quote != '"' && quote != '\'') return "";
    const std::size_t end = attrs.find(quote, eq + 2);
    if (end == std::string::npos) return "";
    if (name == "transform" && transform.empty()) {
      transform = attrs.substr(i, end + 1 - i);
      i = end + 1;
      continue;
    }
    if (!presentation_attribute(name)) return "";
    std::string value = attrs.substr(eq + 2, end - eq - 2);
    if (value.find_first_of(";{}<>") != std::string::npos) return "";
    // A bare number is a length in user units; CSS needs the unit.
    if ((name == "stroke-width" || name == "font-size") && !value.empty() &&
        value.find_first_not_of("0123456789.") == std::string::npos) {
      value += "px";
    }
    css += name + ":" + value + ";";
    i = end + 1;
  }
  return css;
}

}  // namespace

std::string classify_svg_groups(std::string& page) {
  std::map<std::string, std::string> class_of;  // CSS declarations -> class name
  std::string out;
  out.reserve(page.size());
  std::size_t i = 0;
  while (i < page.size()) {
    const std::size_t at = page.find("<g ", i);
    if (at == std::string::npos) break;
    const std::size_t close = page.find('>', at);
    if (close == std::string::npos) break;
    out.append(page, i, at - i);
    const bool self_closing = page[close - 1] == '/';
    const std::string attrs = page.substr(at + 3, close - at - 3 - (self_closing ? 1 : 0));
    std::string transform;
    const std::string css = group_css(attrs, transform);
    if (css.empty()) {
      out.append(page, at, close + 1 - at);
    } else {
      auto [it, inserted] = class_of.emplace(css, "");
      if (inserted) it->second = "g" + std::to_string(class_of.size());
      out += "<g " + (transform.empty() ? std::string() : transform + " ") + "class=\"" +
             it->second + (self_closing ? "\"/>" : "\">");
    }
    i = close + 1;
  }
  out.append(page, i, std::string::npos);
  page.swap(out);
  std::string rules;
  for (const auto& [css, name] : class_of) rules += "g." + name + "{" + css + "}\n";
  return rules;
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
      result = compact_svg(prefix_svg_ids(text.substr(start), id_prefix));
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

namespace {

/// A temporary folder for one gnuplot run, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::error_code ec;
    std::string tmpl =
        (std::filesystem::temp_directory_path(ec) / "lincov_mc_plot_XXXXXX").string();
    if (!ec && ::mkdtemp(tmpl.data()) != nullptr) path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

struct BatchRun {
  std::size_t begin = 0;
  std::size_t end = 0;
  std::unique_ptr<TempDir> dir;
  FILE* pipe = nullptr;
};

std::filesystem::path batch_svg(const BatchRun& run, std::size_t i) {
  return run.dir->path() / ("plot_" + std::to_string(i) + ".svg");
}

}  // namespace

void run_gnuplot_batch(const std::string& gnuplot, std::vector<GnuplotFigure>& figures,
                       int processes) {
  if (figures.empty()) return;
  const std::size_t n_runs =
      std::min<std::size_t>(figures.size(), static_cast<std::size_t>(std::max(1, processes)));
  std::vector<BatchRun> runs(n_runs);
  for (std::size_t r = 0; r < n_runs; ++r) {
    BatchRun& run = runs[r];
    run.begin = figures.size() * r / n_runs;
    run.end = figures.size() * (r + 1) / n_runs;
    run.dir = std::make_unique<TempDir>();
    if (run.dir->path().empty()) continue;
    const std::filesystem::path script = run.dir->path() / "plots.gp";
    {
      std::ofstream out(script);
      for (std::size_t i = run.begin; i < run.end; ++i) {
        const GnuplotFigure& f = figures[i];
        out << "reset session\nset terminal svg size " << f.width << "," << f.height
            << " noenhanced font 'sans,11' background rgb 'white'\n"
            << "set output " << gp_string(batch_svg(run, i).string()) << "\n"
            << f.body << "\nunset output\n";
      }
    }
    const std::string cmd = shell_quote(gnuplot) + " >/dev/null 2>/dev/null";
    run.pipe = ::popen(cmd.c_str(), "w");
    if (run.pipe != nullptr) {
      const std::string line = "load " + gp_string(script.string()) + "\n";
      std::fputs(line.c_str(), run.pipe);
      std::fflush(run.pipe);
    }
  }
  for (BatchRun& run : runs) {
    const int status = run.pipe != nullptr ? ::pclose(run.pipe) : -1;
    for (std::size_t i = run.begin; i < run.end; ++i) {
      GnuplotFigure& f = figures[i];
      std::string text;
      if (status == 0) text = read_file(batch_svg(run, i));
      const std::size_t start = text.find("<svg");
      if (status == 0 && start != std::string::npos) {
        f.svg = compact_svg(prefix_svg_ids(text.substr(start), f.id_prefix));
      } else {
        f.svg = run_gnuplot(gnuplot, f.body, f.width, f.height, f.id_prefix, f.error);
      }
    }
    run.dir.reset();
  }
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
