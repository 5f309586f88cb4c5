#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <random>

namespace unscatter::testing {

std::filesystem::path source_dir() {
  return UNSCATTER_SOURCE_DIR;
}

std::filesystem::path find_shared_data() {
  std::filesystem::path data = source_dir() / ".." / "shared" / "data";
  if (std::filesystem::is_directory(data / "meshes")) return std::filesystem::canonical(data);
  return {};
}

TempDir::TempDir() {
  std::random_device rd;
  auto base = std::filesystem::temp_directory_path();
  for (;;) {
    path = base / ("unscatter_test_" + std::to_string(rd()));
    if (std::filesystem::create_directory(path)) break;
  }
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

int run_unscatter(const std::string& args, std::string* output) {
  std::string command = std::string("'") + UNSCATTER_BINARY + "' " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), n);
  int status = pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace unscatter::testing
