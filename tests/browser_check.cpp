#include "tests/browser_check.h"

#include "formats/report_html.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace unscatter::testing {
namespace {

constexpr const char* kChromium = "/usr/bin/chromium";
// Far above a normal load (about 2 s), but a hung browser must not hold the test until ctest's
// timeout.
constexpr int kTimeoutSeconds = 60;

/// `text` as one single-quoted shell word.
std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

/// A file:// URL of an absolute path (the report page's own percent-encoding).
std::string file_url(const std::filesystem::path& path) {
  return "file://" + url_path(path.string());
}

/// The value of data-images-loaded on the <body> tag, or empty.
std::string body_images_loaded(const std::string& dom) {
  const size_t body = dom.find("<body");
  if (body == std::string::npos) return {};
  const size_t end = dom.find('>', body);
  const std::string tag = dom.substr(body, end == std::string::npos ? end : end - body);
  const std::string key = "data-images-loaded=\"";
  const size_t at = tag.find(key);
  if (at == std::string::npos) return {};
  const size_t start = at + key.size();
  const size_t close = tag.find('"', start);
  if (close == std::string::npos) return {};
  return tag.substr(start, close - start);
}

std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// A fresh folder under the temporary directory, removed on destruction.
struct ScratchDir {
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "unscatter_chromium_XXXXXX");
    std::vector<char> buffer(pattern.begin(), pattern.end());
    buffer.push_back('\0');
    if (mkdtemp(buffer.data()) != nullptr) path = buffer.data();
  }
  ~ScratchDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  std::filesystem::path path;
};

}  // namespace

bool chromium_available() {
  return access(kChromium, X_OK) == 0;
}

BrowserPage load_in_chromium(const std::filesystem::path& html) {
  BrowserPage page;
  if (!chromium_available()) {
    page.error = std::string(kChromium) + " not found (apt-get install chromium)";
    return page;
  }
  std::error_code ec;
  const std::filesystem::path absolute = std::filesystem::absolute(html, ec);
  if (ec || !std::filesystem::is_regular_file(absolute)) {
    page.error = html.string() + ": no such file";
    return page;
  }
  // A fresh profile per load: no cache, cookies or first-run state carried between tests, and
  // two test processes never share one (Chromium locks its profile).
  ScratchDir scratch;
  if (scratch.path.empty()) {
    page.error = "cannot create a temporary folder for the Chromium profile";
    return page;
  }
  const std::filesystem::path profile = scratch.path / "profile";
  const std::filesystem::path errors = scratch.path / "stderr.txt";
  // --headless is the new headless mode on current Chromium; --virtual-time-budget lets the
  // page's load handlers run before --dump-dom serializes it. The --disable-* flags keep the
  // browser off the network (updaters, sync, QUIC probes), so the test works offline and
  // proves nothing was fetched. stderr goes to a file: Chromium logs D-Bus noise there even
  // when all is well.
  const std::string command =
      "timeout -k 5 " + std::to_string(kTimeoutSeconds) + " " + kChromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --user-data-dir=" +
      shell_quote(profile.string()) + " --virtual-time-budget=5000 --dump-dom " +
      shell_quote(file_url(absolute)) + " 2>" + shell_quote(errors.string());
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) {
    page.error = "cannot start " + std::string(kChromium);
    return page;
  }
  std::array<char, 65536> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) page.dom.append(buffer.data(), n);
  const int status = pclose(pipe);
  const int exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  page.ran = exit_code == 0 && page.dom.find("<html") != std::string::npos;
  if (!page.ran) {
    std::string log = file_text(errors);
    if (log.size() > 4000) log = "..." + log.substr(log.size() - 4000);
    page.error = exit_code == 124
                     ? "chromium timed out after " + std::to_string(kTimeoutSeconds) + " s"
                     : "chromium exited with status " + std::to_string(exit_code);
    if (page.dom.find("<html") == std::string::npos) page.error += " and printed no document";
    page.error += "; stderr:\n" + log;
  }
  page.images_loaded = body_images_loaded(page.dom);
  return page;
}

}  // namespace unscatter::testing
