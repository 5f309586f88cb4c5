#pragma once
// Opening a local HTML page in headless Chromium, for the tests of pages the project writes
// (the job report): the DOM as the browser has it after the page's scripts ran.
#include <filesystem>
#include <string>

namespace unscatter::testing {

/// What headless Chromium made of a page.
struct BrowserPage {
  bool ran = false;           ///< Chromium exited normally and printed a document
  std::string dom;            ///< the serialized DOM after the page's scripts ran
  std::string images_loaded;  ///< the body's data-images-loaded attribute ("N/M"), or empty
  std::string error;          ///< why it did not run (with Chromium's stderr), when !ran
};

/// Whether /usr/bin/chromium (Debian's package, installed by packaging/install-deps.sh) is there.
bool chromium_available();

/// Loads `html` (a local file) in headless Chromium with a fresh, deleted-after profile, no
/// network services and 5 s of virtual time, and returns the DOM it dumps. Never throws: a
/// Chromium that fails or hangs (killed after 60 s) gives ran == false and the reason in error.
BrowserPage load_in_chromium(const std::filesystem::path& html);

}  // namespace unscatter::testing
