#pragma once
// Checkpoints of the refinement loop (DESIGN section 1: "the loop state is checkpointed so a
// killed job resumes"): after every iteration the loop state goes to
// DIR.partial/checkpoint/loop.ckpt in one atomic write, with a fingerprint of what the job was
// made from, so `print --resume` continues only the same job.
#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/refine/refine_loop.h"

namespace unscatter {

/// What a job was made from: a checkpoint resumes only a job with the same three.
struct JobFingerprint {
  std::string model;     ///< hash of the model file's bytes (and its name)
  std::string profile;   ///< hash of the resolved profile's numbers and table
  std::string settings;  ///< the settings as the manifest records them (threads aside)
};

/// The checkpoint file of a job folder's partial sibling.
std::filesystem::path checkpoint_file(const std::filesystem::path& partial_folder);

/// Writes the state atomically (a kill leaves the previous checkpoint or this one, whole).
void write_checkpoint(const std::filesystem::path& file, const JobFingerprint& fingerprint,
                      const RefineLoopState& state);

/// read_checkpoint's solution size that checks the header only (before the job is prepared).
inline constexpr std::size_t kHeaderOnly = std::size_t(-1);

/// Reads a checkpoint and checks it belongs to `expected` and holds `solution_size` voxels;
/// throws InputError naming the file and what differs (model, profile or settings), or why it
/// cannot be read.
RefineLoopState read_checkpoint(const std::filesystem::path& file, const JobFingerprint& expected,
                                std::size_t solution_size);

/// A 64-bit FNV-1a hash of bytes, as 16 hex digits.
std::string fnv1a_hex(const std::string& bytes);

}  // namespace unscatter
