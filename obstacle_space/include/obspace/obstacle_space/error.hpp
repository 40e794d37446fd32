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

/// Throws InvalidInput unless alpha is a finite number strictly inside (0, 1).
void requireAlpha(double alpha);

}  // namespace obspace
