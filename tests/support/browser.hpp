#pragma once

/// @file
/// Renders an HTML file in a real browser — headless Chromium (Debian package `chromium`) — for
/// the report tests: the DOM after the page's scripts ran, and every message the page wrote to
/// the console (an uncaught exception, console.error, a resource that failed to load).

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace lincov_mc::testing {

/// The Chromium executable: $LINCOV_MC_CHROMIUM if set, else `chromium` or `chromium-browser`
/// found on PATH; nullopt if none is there.
std::optional<std::string> find_chromium();

/// What one headless run saw.
struct BrowserRender {
  int exit_status = -1;                       ///< Chromium's exit status (0 on success)
  std::string dom;                            ///< the serialized DOM (--dump-dom)
  std::vector<std::string> console_messages;  ///< the page's console lines, from its log
  std::string log;                            ///< Chromium's whole stderr (for failure messages)
};

/// Loads `html` (file://) in headless Chromium with `--dump-dom` and console logging to stderr
/// (`--enable-logging=stderr --v=0`: each console message is a line with "CONSOLE"), in a fresh
/// profile folder, under a 120 s timeout. If `screenshot` is given, a second run writes a PNG of
/// the top `width`×`height` pixels of the page there.
BrowserRender render_in_chromium(const std::string& chromium, const std::filesystem::path& html,
                                 const std::optional<std::filesystem::path>& screenshot = {},
                                 int width = 1400, int height = 2000);

/// Every id of `ids` is in `dom` as an element whose next `</figure>` comes after an `<svg`: a
/// report plot (docs/report.md, "Plot ids") that was drawn. The failure names the first missing.
::testing::AssertionResult EveryPlotDrawn(const std::string& dom,
                                          const std::vector<std::string>& ids);

/// A report page rendered cleanly with exactly `ids` drawn: Chromium exited 0, the page wrote
/// nothing to the console, its script counted ids.size() drawn figures
/// (`data-plots-rendered`), and EveryPlotDrawn(). The failure says which and shows the log.
::testing::AssertionResult RenderedWithEveryPlot(const BrowserRender& page,
                                                 const std::vector<std::string>& ids);

}  // namespace lincov_mc::testing
