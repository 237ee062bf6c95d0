// Typed errors of the core library. The library throws these and never prints or exits;
// a tool turns them into one line on stderr and an exit status (tools/common/cli.hpp).
#pragma once

#include <stdexcept>
#include <string>

namespace cdmp {

/// Base of every error the library throws. what() is the full one-line message, already
/// prefixed with the place (file:line, file:/hdf5/path, file:/json/pointer) when one is known.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// Malformed or invalid input data: a file that does not follow its format, a number that is
/// not finite, a quaternion that is not unit, time that does not increase. Exit status 1.
class DataError : public Error {
 public:
  /// `where` is the place in the input ("demo.csv:17", "db.h5:/demo_03/time",
  /// "dmp.json:/dmps/0/tau"); it may be empty when no place is known.
  DataError(std::string where, const std::string& what)
      : Error(where.empty() ? what : where + ": " + what), where_(std::move(where)) {}
  const std::string& where() const noexcept { return where_; }

 private:
  std::string where_;
};

/// An input or output operation failed (cannot open, short write, failed close). Exit status 1.
class IoError : public Error {
 public:
  using Error::Error;
};

/// A numerical method failed (singular system, no convergence). Exit status 1.
class NumericalError : public Error {
 public:
  using Error::Error;
};

/// The request itself is wrong (incompatible options, a query of the wrong dimension given on
/// the command line). Tools map it to exit status 2.
class UsageError : public Error {
 public:
  using Error::Error;
};

}  // namespace cdmp
