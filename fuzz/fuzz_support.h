#pragma once
// What the libFuzzer harnesses share: a scratch folder of the process, the
// input bytes written to a file in it (libspine's readers take paths), and
// the rule on exceptions.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>

#include "core/error.h"

namespace spine::fuzz {

/// A folder of this process's own under the temporary folder, removed at
/// exit (several fuzzing processes may run at once).
const std::filesystem::path& ScratchDir();

/// Writes the input bytes to `path`, replacing the file.
void WriteInput(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size);

/// Copies `from` to `to` (creating its folder), replacing it; aborts if
/// `from` is missing (a harness's fixed files come from share/examples).
void CopyFixture(const std::filesystem::path& from, const std::filesystem::path& to);

/// Stops the process with `message` on stderr: libFuzzer records the input
/// as a crash.
[[noreturn]] void Fail(const std::string& harness, const std::string& message);

/// Runs `read`. InputError is a reader's documented answer to bad input and
/// passes; any other exception breaks that contract (a tool would report
/// "failed", exit code 1, instead of naming the bad field) and stops the
/// process with its type and message.
template <class Read>
void ExpectOnlyInputError(const char* harness, Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    Fail(harness,
         std::string("exception other than InputError: ") + typeid(e).name() + ": " + e.what());
  }
}

}  // namespace spine::fuzz
