#pragma once
// Error types of libspine.
//
// Two kinds of failure, as in Drake: a user's bad input throws InputError
// (tools map it to exit code 2), a broken programmer assumption throws
// std::logic_error. Numerical non-convergence is not an exception: it is a
// status in the result struct of the algorithm.

#include <stdexcept>
#include <string>

namespace spine {

/// Bad input data. what() names the file, the field and the offending value,
/// e.g. "patient.json: vertebrae.T7.pedicle_left_superior: expected 3 finite
/// numbers, got [1.0, null, 3.0]".
/// `text` with every ASCII control character (bytes 0x00-0x1f and 0x7f,
/// newlines and escape sequences included) written as \xHH, so that text
/// taken from a file cannot move a terminal's cursor or forge a line of a
/// log. UTF-8 passes unchanged.
std::string EscapeControlCharacters(const std::string& text);

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& field, const std::string& problem);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }

 private:
  std::string file_;
  std::string field_;
};

}  // namespace spine
