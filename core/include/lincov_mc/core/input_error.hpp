#pragma once

/// @file
/// The exception for bad user input (a scenario file, a command-line value): one line naming the
/// file, line, column, key, what was expected and what was found.

#include <stdexcept>
#include <string>

namespace lincov_mc::core {

/// A place in an input file. Line and column count from 1; 0 means "not known" (a file that
/// cannot be opened, a value set by an override rather than read from the file).
struct SourceLocation {
  std::string file;  ///< the path as given by the user
  int line = 0;      ///< 1-based line, 0 if unknown
  int column = 0;    ///< 1-based column, 0 if unknown
};

/// Bad input. `what()` is ONE line of the form
///
///     scenarios/example_a.toml:42:1: key 'sensors.gyro.bias_sigma3_deg_per_hr': expected a
///     non-negative number [deg/h], found -3.0
///
/// (shown wrapped here), i.e. `file:line:column: message`, or `file: message` when the line is
/// not known. Newlines in any part are escaped, so the message is always a single line.
class InputError : public std::runtime_error {
 public:
  /// @param where file, line and column of the offending key, value or table
  /// @param key full dotted path of the key, e.g. "sensors.gyro.bias_sigma3_deg_per_hr"
  ///        ("" for a syntax error or an unreadable file)
  /// @param expected what a valid input would have been, e.g. "a non-negative number [deg/h]"
  /// @param found what the input holds, e.g. "-3.0"
  /// @param message the text after the location; if empty, it is composed as
  ///        "key '<key>': expected <expected>, found <found>"
  InputError(SourceLocation where, std::string key, std::string expected, std::string found,
             std::string message = {});

  /// The file, line and column.
  const SourceLocation& where() const { return where_; }
  /// The file as given by the user.
  const std::string& file() const { return where_.file; }
  /// The 1-based line, 0 if unknown.
  int line() const { return where_.line; }
  /// The 1-based column, 0 if unknown.
  int column() const { return where_.column; }
  /// The full dotted key path ("" when the error concerns no key).
  const std::string& key() const { return key_; }
  /// What a valid input would have been.
  const std::string& expected() const { return expected_; }
  /// What the input holds.
  const std::string& found() const { return found_; }
  /// The message without the location prefix.
  const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string key_;
  std::string expected_;
  std::string found_;
  std::string message_;
};

}  // namespace lincov_mc::core
