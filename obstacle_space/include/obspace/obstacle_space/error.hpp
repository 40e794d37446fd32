#pragma once
/// \file
/// Errors raised at obspace's boundary: bad samples, bad alpha, bad files, bad options.

#include <stdexcept>
#include <string>

namespace obspace {

/// Thrown when input handed to obspace is unusable. The message says what is wrong and where
/// (file and line, sample row, option name), in one line fit for a command-line error.
class InvalidInput : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Thrown when a file the input names is not there (a model, certificate, scene or samples file):
/// an InvalidInput, so callers that catch that see it, and one the Python binding raises as
/// FileNotFoundError.
class MissingFile : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// Throws InvalidInput unless alpha is a finite number strictly inside (0, 1).
void requireAlpha(double alpha);

}  // namespace obspace
