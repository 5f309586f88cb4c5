#include "driver/checkpoint.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "formats/atomic_output.h"
#include "formats/json_text.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[] = "unscatter-checkpoint/1\n";

void append_values(std::string& out, const SolutionValues& values) {
  const size_t bytes = values.size() * sizeof(glm::vec3);
  const size_t at = out.size();
  out.resize(at + bytes);
  if (bytes) std::memcpy(out.data() + at, values.data(), bytes);
}

nlohmann::json record_json(const IterationRecord& r) {
  return {{"iteration", r.iteration},
          {"spp", r.spp},
          {"mean_de2000", r.mean_delta_e},
          {"p95_de2000", r.p95_delta_e},
          {"halftone_seconds", r.halftone_seconds},
          {"predict_seconds", r.predict_seconds},
          {"refine_seconds", r.refine_seconds}};
}

IterationRecord record_from(const nlohmann::json& j) {
  IterationRecord r;
  r.iteration = j.at("iteration");
  r.spp = j.at("spp");
  r.mean_delta_e = j.at("mean_de2000");
  r.p95_delta_e = j.at("p95_de2000");
  r.halftone_seconds = j.at("halftone_seconds");
  r.predict_seconds = j.at("predict_seconds");
  r.refine_seconds = j.at("refine_seconds");
  return r;
}

}  // namespace

fs::path checkpoint_file(const fs::path& partial_folder) {
  return partial_folder / "checkpoint" / "loop.ckpt";
}

std::string fnv1a_hex(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

void write_checkpoint(const fs::path& file, const JobFingerprint& fingerprint,
                      const RefineLoopState& state) {
  nlohmann::json header = {{"model", fingerprint.model},
                           {"profile", fingerprint.profile},
                           {"settings", fingerprint.settings},
                           {"next_iteration", state.next_iteration},
                           {"finished", state.finished},
                           {"best_iteration", state.best_iteration},
                           {"best_mean_de2000", state.best_mean_delta_e},
                           {"voxels", state.values.size()},
                           {"history", nlohmann::json::array()}};
  for (const IterationRecord& r : state.history) header["history"].push_back(record_json(r));
  const std::string text = json_text(header);
  std::string bytes = kMagic;
  bytes += std::to_string(text.size()) + "\n" + text;
  append_values(bytes, state.values);
  append_values(bytes, state.best);
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  write_file_atomically(file, bytes);
}

RefineLoopState read_checkpoint(const fs::path& file, const JobFingerprint& expected,
                                std::size_t solution_size) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": no checkpoint to resume from");
  std::ostringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  const size_t magic = std::strlen(kMagic);
  if (bytes.compare(0, magic, kMagic) != 0)
    throw InputError(file.string() + ": not an unscatter checkpoint");
  const size_t newline = bytes.find('\n', magic);
  if (newline == std::string::npos) throw InputError(file.string() + ": truncated checkpoint");
  size_t length = 0;
  try {
    length = std::stoul(bytes.substr(magic, newline - magic));
  } catch (...) {
    throw InputError(file.string() + ": damaged checkpoint header");
  }
  if (newline + 1 + length > bytes.size())
    throw InputError(file.string() + ": truncated checkpoint");
  nlohmann::json header;
  RefineLoopState state;
  try {
    header = nlohmann::json::parse(bytes.substr(newline + 1, length));
    for (const char* key : {"model", "profile", "settings"}) {
      const std::string have = header.at(key);
      const std::string want = std::string(key) == "model"     ? expected.model
                               : std::string(key) == "profile" ? expected.profile
                                                               : expected.settings;
      if (have != want)
        throw InputError(file.string() + ": the checkpoint is of another job (its " +
                         std::string(key) +
                         " differs); run without --resume to start this job over");
    }
    if (solution_size == kHeaderOnly) return state;
    state.next_iteration = header.at("next_iteration");
    state.finished = header.at("finished");
    state.best_iteration = header.at("best_iteration");
    state.best_mean_delta_e = header.at("best_mean_de2000");
    for (const auto& r : header.at("history")) state.history.push_back(record_from(r));
    if (header.at("voxels").get<size_t>() != solution_size)
      throw InputError(file.string() + ": the checkpoint's solution has " +
                       std::to_string(header.at("voxels").get<size_t>()) + " voxels, the job " +
                       std::to_string(solution_size));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string() + ": damaged checkpoint (" + std::string(e.what()) + ")");
  }
  const size_t payload = solution_size * sizeof(glm::vec3);
  const size_t at = newline + 1 + length;
  if (bytes.size() != at + 2 * payload) throw InputError(file.string() + ": truncated checkpoint");
  state.values.resize(solution_size);
  state.best.resize(solution_size);
  if (payload) {
    std::memcpy(state.values.data(), bytes.data() + at, payload);
    std::memcpy(state.best.data(), bytes.data() + at + payload, payload);
  }
  return state;
}

}  // namespace unscatter
