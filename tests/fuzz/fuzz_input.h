#pragma once
// What every fuzz target shares: the input written to a file of a fixed name in a folder of
// this process (the readers take paths), and the rule that a reader may only end in one of
// the project's errors. Anything else (a crash, a sanitizer report, another exception, a
// leak, a hang, an allocation over libFuzzer's limit) is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

namespace unscatter::fuzz {

/// This process's scratch folder (created once, under $TMPDIR or /tmp).
const std::filesystem::path& scratch_dir();

/// Writes `size` bytes at `data` to scratch_dir() / name and returns the path.
std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, size_t size);

/// Writes a small valid 2 x 2 PNG as scratch_dir() / "t.png" (once per process), for the
/// inputs that name a texture beside the model.
void write_scratch_texture();

/// Writes `text` to scratch_dir() / name.
void write_text(const std::string& name, const std::string& text);

}  // namespace unscatter::fuzz

/// Runs `body`; returns normally when it succeeds or throws unscatter::Error (the readers'
/// one-line errors), and aborts the run, so libFuzzer keeps the input, on any other exception.
#define UNSCATTER_FUZZ_EXPECT_ERRORS_ONLY(body)                                             \
  try {                                                                                     \
    body;                                                                                   \
  } catch (const unscatter::Error&) {                                                       \
  } catch (const std::exception& e) {                                                       \
    std::fprintf(stderr, "fuzz: an exception other than unscatter::Error: %s\n", e.what()); \
    std::abort();                                                                           \
  }
