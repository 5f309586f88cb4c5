#pragma once
// The few named errors of unscatter. Every message is one line that names the file, the element
// and the problem, so a host can print it as it is.
#include <stdexcept>
#include <string>

namespace unscatter {

/// Base of every error unscatter throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A model file that cannot be read or printed (unreadable, truncated, empty, open, too big).
class InputError : public Error {
 public:
  using Error::Error;
};

/// A printer profile that does not validate (unknown key, wrong unit, bad value, cycle).
class ProfileError : public Error {
 public:
  using Error::Error;
};

/// Writing the job's output failed (disk full, folder exists, permissions).
class OutputError : public Error {
 public:
  using Error::Error;
};

/// The user or host asked a running job to stop.
class CancelledError : public Error {
 public:
  using Error::Error;
};

}  // namespace unscatter
