// Error handling: two channels, as in Pinocchio and KDL.
//
// Misuse of the API (a missing file, an unknown link, an array of the wrong
// shape, NaN in an input) throws one of the exceptions below at the API
// boundary, with a message that names the offending item, what was expected
// and what was received. Solver outcomes inside the control loop never throw:
// they are reported as a kinstack::Status (see status.hpp).
#pragma once

#include <stdexcept>
#include <string>

namespace kinstack {

/// Root of every exception kinstack throws (Python: kinstack.Error).
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be opened or read (Python: kinstack.FileError, an OSError).
class FileError : public Error {
 public:
  using Error::Error;
};

/// A robot description is invalid: malformed URDF, unknown link or joint,
/// unsupported joint type, a chain without degrees of freedom
/// (Python: kinstack.ModelError, a ValueError).
class ModelError : public Error {
 public:
  using Error::Error;
};

/// An argument is invalid: unknown name, inconsistent thresholds, value out of
/// range (Python: kinstack.InvalidArgumentError, a ValueError).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// An array has the wrong shape (Python: kinstack.ShapeError).
class ShapeError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

/// An input contains NaN or infinity (Python: kinstack.NonFiniteError).
class NonFiniteError : public InvalidArgument {
 public:
  using InvalidArgument::InvalidArgument;
};

}  // namespace kinstack
